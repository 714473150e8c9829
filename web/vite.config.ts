import { defineConfig } from "vitest/config";

// The dashboard is served by the FastAPI app at `/` and `/s/{slug}`, assets under `/assets`
// (and `/s/assets`): the built page names them relatively (`base: "./"`), so it also works
// behind a reverse proxy that serves the app under a path prefix.
// In development, `npm run dev` proxies the API to a running `dizzy serve` (DIZZY_API,
// default http://127.0.0.1:8000).
const api = process.env.DIZZY_API ?? "http://127.0.0.1:8000";

export default defineConfig({
  base: "./",
  build: {
    outDir: "dist",
    assetsDir: "assets",
    sourcemap: true,
    chunkSizeWarningLimit: 800,
  },
  server: {
    proxy: {
      "/api": api,
      "/healthz": api,
    },
  },
  test: {
    include: ["src/**/*.test.ts"],
    environment: "node",
  },
});
