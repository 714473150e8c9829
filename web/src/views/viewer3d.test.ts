import { describe, expect, it } from "vitest";
import { isSoftwareRenderer, sameCamera } from "./viewer3d";

describe("viewer3d helpers", () => {
  it("tells software WebGL from a GPU", () => {
    expect(isSoftwareRenderer("ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)")).toBe(true);
    expect(isSoftwareRenderer("llvmpipe (LLVM 15.0.6, 256 bits)")).toBe(true);
    expect(isSoftwareRenderer("ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11 vs_5_0 ps_5_0, D3D11)")).toBe(false);
    expect(isSoftwareRenderer("Apple M2")).toBe(false);
  });

  it("compares cameras within the client's float rounding", () => {
    const a = { position: [0, -3.264, 1.728] as [number, number, number], look_at: [0, 0, -0.1] as [number, number, number], up_direction: [0, 0, 1] as [number, number, number] };
    const echo = { ...a, position: [-2e-16, -3.2640000000000007, 1.7280000000000004] as [number, number, number] };
    expect(sameCamera(a, echo)).toBe(true);
    expect(sameCamera(a, { ...a, position: [0.5, -3.264, 1.728] })).toBe(false);
    expect(sameCamera(null, null)).toBe(true);
    expect(sameCamera(a, null)).toBe(false);
  });
});
