"""The note's experiments as named, parameterised simulator scenarios.

Each scenario is a frozen dataclass of parameters (real units in the names, an attribute
docstring under every field, defaults as in W. Premerlani's 2011 note "Fast Rotations"):
the sensor model and rig options shared by all (:class:`Scenario`) plus the timeline of its
experiment. :data:`SCENARIOS` maps each name to its default parameter set;
:func:`simulate` applies validated overrides (values may be strings, as from a command line)
and runs the simulator; :func:`scenario_docs` lists everything for the CLI and the API.

Scenarios: ``dizzy_spin`` (figs 1–4, 7–8), ``autocal`` (figs 9–12), ``strobe`` (figs 13–14),
``tilted_turntable`` (figs 15–16), ``spinning_dive`` (the 500 °/s, 5 % gain error example).
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import math
import textwrap
import typing
from dataclasses import dataclass, fields, replace
from typing import Any, ClassVar

from pydantic import ConfigDict, TypeAdapter, ValidationError, with_config

from estimator import sim
from estimator.errors import ParamError
from estimator.log import ImuLog
from estimator.sim import Rig, SensorModel, Step

_CONFIG = ConfigDict(use_attribute_docstrings=True, extra="forbid", allow_inf_nan=False)
_NONE_WORDS = ("none", "null", "off", "")


@with_config(_CONFIG)
@dataclass(frozen=True)
class Scenario:
    """Rig and sensor parameters shared by every scenario (all in real units)."""

    name: ClassVar[str] = ""
    figures: ClassVar[str] = ""

    rate_hz: float = 40.0
    """IMU sample rate, Hz. The 2011 UDB4 logged at 40 Hz."""
    jitter_s: float = 0.0
    """Standard deviation of the sample-time jitter, s (< 0.5/rate_hz; clipped at ±0.45/rate_hz)."""
    ramp_s: float = 1.0
    """Time the platter takes to spin up or down between speeds, s."""
    tilt_deg: float = 0.0
    """Power-up misalignment: tilt of the gyro triad against the accelerometer, degrees.
    A level board spinning at ω_z then reads ω_x, ω_y ≈ ω_z·tilt."""
    tilt_azimuth_deg: float = 0.0
    """Direction of the misalignment's tilt axis in the body x-y plane, degrees from body x
    (left wing) toward y (nose)."""
    gain_err_x: float = 0.0
    """Gyro x (roll, left wing) scale factor error, fraction (0.03 = reads 3 % high)."""
    gain_err_y: float = 0.0
    """Gyro y (pitch, nose) scale factor error, fraction."""
    gain_err_z: float = 0.0
    """Gyro z (yaw, down) scale factor error, fraction."""
    bias_x_dps: float = 0.0
    """Gyro x bias, °/s."""
    bias_y_dps: float = 0.0
    """Gyro y bias, °/s."""
    bias_z_dps: float = 0.0
    """Gyro z bias, °/s."""
    gyro_noise_dps: float = 0.05
    """Gyro white noise, standard deviation per sample, °/s."""
    gyro_lsb_dps: float | None = None
    """Gyro quantization step, °/s; none = not quantized."""
    accel_noise_g: float = 0.002
    """Accelerometer white noise, standard deviation per sample, g."""
    accel_lsb_g: float | None = None
    """Accelerometer quantization step, g; none = not quantized."""
    mag: bool = True
    """Whether the board has a magnetometer."""
    mag_rate_hz: float = 4.0
    """Magnetometer update rate, Hz (<= rate_hz; rows in between are empty). 4 Hz on the UDB4."""
    mag_latency_s: float = 0.085
    """Magnetometer latency: a reading at t reports the attitude of t − latency, s.
    0.085 s as the note measured on the UDB4 (what the `full` preset compensates)."""
    mag_dip_deg: float = 60.0
    """Dip (inclination) of the earth field below the horizon, degrees; the field points north."""
    mag_noise: float = 0.002
    """Magnetometer white noise per reading, as a fraction of the field strength."""
    radius_m: float = 0.0
    """Distance of the board from the platter's centre, along the platter's x axis, m."""
    mount_roll_deg: float = 0.0
    """Roll of the board on the platter, degrees (as MatrixPilot's roll)."""
    mount_pitch_deg: float = 0.0
    """Pitch of the board on the platter, degrees (nose up +)."""
    mount_heading_deg: float = 0.0
    """Heading of the board's nose on the platter at t = 0, degrees clockwise from north."""
    table_tilt_deg: float = 0.0
    """Tilt of the turntable's axis from vertical, degrees, about the base's x (West) axis."""

    def __post_init__(self) -> None:
        types = _field_types(type(self))
        for f in fields(self):
            _check_field(f.name, getattr(self, f.name), types[f.name])
        _at_least("rate_hz", self.rate_hz, 0.0, open_=True)
        _at_least("mag_rate_hz", self.mag_rate_hz, 0.0, open_=True)
        if self.mag_rate_hz > self.rate_hz:
            raise ParamError(
                f"mag_rate_hz must be <= rate_hz ({self.rate_hz}), got {self.mag_rate_hz}",
                field="mag_rate_hz",
            )
        if self.jitter_s >= 0.5 / self.rate_hz:
            raise ParamError(
                f"jitter_s must be < 0.5/rate_hz = {0.5 / self.rate_hz}, got {self.jitter_s}",
                field="jitter_s",
            )
        for axis in "xyz":
            _at_least(f"gain_err_{axis}", getattr(self, f"gain_err_{axis}"), -1.0, open_=True)
        for name in ("gyro_lsb_dps", "accel_lsb_g"):
            if getattr(self, name) is not None:
                _at_least(name, getattr(self, name), 0.0, open_=True)
        if abs(self.mag_dip_deg) > 90.0:
            raise ParamError(
                f"mag_dip_deg must be in [-90, 90], got {self.mag_dip_deg}", field="mag_dip_deg"
            )
        if self.duration_s() <= 0.0:
            raise ParamError("the scenario's phases add up to no time at all", field="rest_after_s")

    # --- what each scenario defines -------------------------------------------------------

    def steps(self) -> list[Step]:
        """The experiment's timeline (every channel starts at 0 at t = 0)."""
        raise NotImplementedError

    def start_tilt_deg(self) -> float:
        """Turntable axis tilt at t = 0, degrees."""
        return self.table_tilt_deg

    # --- derived ----------------------------------------------------------------------------

    def duration_s(self) -> float:
        """Length of the log, s (the sum of the steps)."""
        return sum(step.duration_s for step in self.steps())

    def phases(self) -> list[tuple[str, float, float]]:
        """(label, start s, end s) of every phase of the timeline."""
        return sim.step_spans(self.steps())

    def rig(self) -> Rig:
        """The turntable rig running this scenario's timeline."""
        return Rig.from_steps(
            self.steps(),
            start={"tilt_deg": self.start_tilt_deg()},
            mount_deg=(self.mount_roll_deg, self.mount_pitch_deg, self.mount_heading_deg),
            radius_m=self.radius_m,
        )

    def sensors(self) -> SensorModel:
        """The sensor model of this scenario's board."""
        az, tilt = math.radians(self.tilt_azimuth_deg), math.radians(self.tilt_deg)
        dip = math.radians(self.mag_dip_deg)
        field = (0.0, math.cos(dip), math.sin(dip)) if self.mag else None
        bias = (self.bias_x_dps, self.bias_y_dps, self.bias_z_dps)
        return SensorModel(
            rate_hz=self.rate_hz,
            jitter_s=self.jitter_s,
            misalign_rotvec_rad=(tilt * math.cos(az), tilt * math.sin(az), 0.0),
            gyro_gain_err=(self.gain_err_x, self.gain_err_y, self.gain_err_z),
            gyro_bias_rad_s=tuple(math.radians(b) for b in bias),  # type: ignore[arg-type]
            gyro_noise_rad_s=math.radians(self.gyro_noise_dps),
            gyro_lsb_rad_s=None if self.gyro_lsb_dps is None else math.radians(self.gyro_lsb_dps),
            accel_noise_g=self.accel_noise_g,
            accel_lsb_g=self.accel_lsb_g,
            mag_field_earth=field,
            mag_rate_hz=self.mag_rate_hz,
            mag_latency_s=self.mag_latency_s,
            mag_noise=self.mag_noise,
        )


def _spin(label: str, duration_s: float, rpm: float | None = None, **kw: float) -> Step:
    return Step(label, duration_s, rpm=rpm, **kw)


@dataclass(frozen=True)
class DizzySpin(Scenario):
    """78 RPM for 10 minutes, stop, 3 minutes at rest: the note's "dizzy" experiment.

    Timeline (defaults): rest 0–10 s, spin-up 10–11 s, 78 RPM 11–611 s, stop 611–612 s,
    rest 612–792 s. Level turntable, 1.5° power-up tilt, magnetometer at 4 Hz with the
    UDB4's 0.085 s latency.
    """

    name: ClassVar[str] = "dizzy_spin"
    figures: ClassVar[str] = "note figs 1-4, 7-8"

    rest_before_s: float = 10.0
    """Rest before spinning up, s."""
    rpm: float = 78.0
    """Platter speed, RPM (78 = 468 °/s)."""
    spin_s: float = 600.0
    """Time at full speed, s (10 minutes in the note)."""
    rest_after_s: float = 180.0
    """Rest after the stop, s (3 minutes in the note)."""
    tilt_deg: float = 1.5
    """Power-up misalignment: tilt of the gyro triad against the accelerometer, degrees.
    1.5° in the note's experiment."""

    def steps(self) -> list[Step]:
        return [
            _spin("rest", self.rest_before_s),
            _spin("spin-up", self.ramp_s, self.rpm),
            _spin(f"spin {self.rpm:g} RPM", self.spin_s),
            _spin("stop", self.ramp_s, 0.0),
            _spin("rest", self.rest_after_s),
        ]


@dataclass(frozen=True)
class Autocal(Scenario):
    """Rest, 33⅓ RPM, 78 RPM, coast down, with a yaw gyro gain error: gain calibration.

    Timeline (defaults): rest 0–20 s, spin-up 20–21 s, 33⅓ RPM 21–141 s, speed-up 141–142 s,
    78 RPM 142–322 s, coast down to rest 322–382 s, rest 382–412 s. +3 % yaw gain error,
    magnetometer at 4 Hz with 0.085 s latency.
    """

    name: ClassVar[str] = "autocal"
    figures: ClassVar[str] = "note figs 9-12"

    rest_before_s: float = 20.0
    """Rest before spinning up, s."""
    rpm_low: float = 100.0 / 3.0
    """First platter speed, RPM (33⅓)."""
    low_s: float = 120.0
    """Time at the first speed, s."""
    rpm: float = 78.0
    """Second platter speed, RPM."""
    high_s: float = 180.0
    """Time at the second speed, s."""
    coast_s: float = 60.0
    """Coast from the second speed down to rest (linear), s."""
    rest_after_s: float = 30.0
    """Rest after coasting to a stop, s."""
    gain_err_z: float = 0.03
    """Gyro z (yaw) scale factor error, fraction: +3 % for the calibration to find."""

    def steps(self) -> list[Step]:
        return [
            _spin("rest", self.rest_before_s),
            _spin("spin-up", self.ramp_s, self.rpm_low),
            _spin(f"spin {self.rpm_low:.4g} RPM", self.low_s),
            _spin("speed-up", self.ramp_s, self.rpm),
            _spin(f"spin {self.rpm:g} RPM", self.high_s),
            _spin("coast", self.coast_s, 0.0),
            _spin("rest", self.rest_after_s),
        ]


@dataclass(frozen=True)
class Strobe(Scenario):
    """Two slow revolutions, then ten at 78 RPM, with 0.085 s magnetometer latency.

    Timeline (defaults): rest 0–10 s, start 10–11 s, 2 revolutions at 6 RPM 11–31 s,
    speed-up 31–32 s, 10 revolutions at 78 RPM 32–39.69 s, stop 39.69–40.69 s,
    rest 40.69–50.69 s.
    """

    name: ClassVar[str] = "strobe"
    figures: ClassVar[str] = "note figs 13-14"

    rest_before_s: float = 10.0
    """Rest before turning, s."""
    slow_rpm: float = 6.0
    """Speed of the slow revolutions, RPM (6 RPM = 36 °/s, 10 s per turn)."""
    slow_revs: float = 2.0
    """Number of slow revolutions (at steady speed, after the ramp)."""
    rpm: float = 78.0
    """Speed of the fast revolutions, RPM."""
    fast_revs: float = 10.0
    """Number of fast revolutions (at steady speed, between the ramps)."""
    rest_after_s: float = 10.0
    """Rest after the stop, s."""
    mag_latency_s: float = 0.085
    """Magnetometer latency, s: 0.085 s as the note measured, 42.5° of heading at 500 °/s."""

    def steps(self) -> list[Step]:
        return [
            _spin("rest", self.rest_before_s),
            _spin("start", self.ramp_s, self.slow_rpm),
            _spin(
                f"{self.slow_revs:g} rev at {self.slow_rpm:g} RPM",
                _revs_time_s(self.slow_revs, self.slow_rpm),
            ),
            _spin("speed-up", self.ramp_s, self.rpm),
            _spin(
                f"{self.fast_revs:g} rev at {self.rpm:g} RPM",
                _revs_time_s(self.fast_revs, self.rpm),
            ),
            _spin("stop", self.ramp_s, 0.0),
            _spin("rest", self.rest_after_s),
        ]


@dataclass(frozen=True)
class TiltedTurntable(Scenario):
    """78 RPM upright, then the turntable tipped 90° onto its side, spun, and turned 360°.

    Timeline (defaults): rest 0–10 s, spin-up 10–11 s, 78 RPM axis vertical 11–71 s,
    stop 71–72 s, pause 72–77 s, tip over 77–82 s, pause 82–87 s, spin-up 87–88 s,
    78 RPM axis horizontal 88–148 s, turn 360° about the vertical while spinning 148–208 s,
    spin 208–238 s, stop 238–239 s, rest 239–259 s.
    """

    name: ClassVar[str] = "tilted_turntable"
    figures: ClassVar[str] = "note figs 15-16"

    rest_before_s: float = 10.0
    """Rest before spinning up, s."""
    rpm: float = 78.0
    """Platter speed, RPM."""
    upright_s: float = 60.0
    """Time at speed with the axis vertical, s."""
    pause_s: float = 5.0
    """Pause at rest before and after tipping the turntable over, s."""
    table_tilt_deg: float = 90.0
    """Tilt of the turntable's axis from vertical after tipping it over, degrees
    (90 = on its side)."""
    tilt_s: float = 5.0
    """Time taken to tip the turntable over (at rest), s."""
    side_s: float = 60.0
    """Time at speed on its side before turning it about the vertical, s."""
    turn_deg: float = 360.0
    """Turn of the whole (spinning) turntable about the vertical, degrees."""
    turn_s: float = 60.0
    """Duration of the turn about the vertical, s."""
    after_turn_s: float = 30.0
    """Time at speed on its side after the turn, s."""
    rest_after_s: float = 20.0
    """Rest after the stop, s."""

    def start_tilt_deg(self) -> float:
        return 0.0

    def steps(self) -> list[Step]:
        return [
            _spin("rest", self.rest_before_s),
            _spin("spin-up", self.ramp_s, self.rpm),
            _spin(f"spin {self.rpm:g} RPM, axis vertical", self.upright_s),
            _spin("stop", self.ramp_s, 0.0),
            _spin("pause", self.pause_s),
            _spin(f"tip over {self.table_tilt_deg:g}°", self.tilt_s, tilt_deg=self.table_tilt_deg),
            _spin("pause", self.pause_s),
            _spin("spin-up", self.ramp_s, self.rpm),
            _spin(f"spin {self.rpm:g} RPM on its side", self.side_s),
            _spin(
                f"turn {self.turn_deg:g}° about the vertical", self.turn_s, yaw_deg=self.turn_deg
            ),
            _spin(f"spin {self.rpm:g} RPM on its side", self.after_turn_s),
            _spin("stop", self.ramp_s, 0.0),
            _spin("rest", self.rest_after_s),
        ]


@dataclass(frozen=True)
class SpinningDive(Scenario):
    """A steady 500 °/s spin about the vertical with a 5 % yaw gyro gain error.

    Timeline (defaults): rest 0–10 s, spin-up 10–12 s, 500 °/s 12–72 s, stop 72–74 s,
    rest 74–94 s. The note: steady yaw error ≈ 25 °/s / Kp ≈ 167° unboosted, 16.7° boosted.
    """

    name: ClassVar[str] = "spinning_dive"
    figures: ClassVar[str] = "the note's 500 °/s, 5 % gain error example"

    rest_before_s: float = 10.0
    """Rest before the spin, s."""
    spin_dps: float = 500.0
    """Spin rate about the vertical, °/s."""
    spin_s: float = 60.0
    """Time at full spin rate, s."""
    rest_after_s: float = 20.0
    """Rest after the spin, s."""
    ramp_s: float = 2.0
    """Time to reach, and to stop from, the spin rate, s."""
    gain_err_z: float = 0.05
    """Gyro z (yaw) scale factor error, fraction: 5 % as in the note's example."""
    mag_latency_s: float = 0.0
    """Magnetometer latency, s: none by default, so the gain error alone sets the yaw error
    (presets with mag_latency_comp then over-compensate: set 0.085 to match them)."""

    def steps(self) -> list[Step]:
        rpm = self.spin_dps / 6.0
        return [
            _spin("rest", self.rest_before_s),
            _spin("spin-up", self.ramp_s, rpm),
            _spin(f"spin {self.spin_dps:g} °/s", self.spin_s),
            _spin("stop", self.ramp_s, 0.0),
            _spin("rest", self.rest_after_s),
        ]


def _revs_time_s(revs: float, rpm: float) -> float:
    """Time for ``revs`` revolutions at ``rpm``, s (0 for a stopped platter)."""
    return 60.0 * revs / abs(rpm) if rpm else 0.0


# --- validation ---------------------------------------------------------------------------


@functools.cache
def _field_types(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _check_field(name: str, value: object, kind: Any) -> None:
    """Type and sign checks every field gets from its type and its name."""
    if kind is bool:
        if not isinstance(value, bool):
            raise ParamError(f"{name} must be true or false, got {value!r}", field=name)
        return
    if value is None and type(None) in typing.get_args(kind):
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParamError(f"{name} must be a number, got {value!r}", field=name)
    if not math.isfinite(value):
        raise ParamError(f"{name} must be a finite number, got {value!r}", field=name)
    nonnegative = name.endswith(("_s", "_revs", "_noise", "noise_dps", "noise_g", "radius_m"))
    if nonnegative or name == "mag_noise":
        _at_least(name, value, 0.0)


def _at_least(name: str, value: float, lo: float, *, open_: bool = False) -> None:
    if value < lo or (open_ and value == lo):
        raise ParamError(
            f"{name} must be {'>' if open_ else '>='} {lo:g}, got {value!r}", field=name
        )


def _convert(name: str, value: Any, kind: Any) -> Any:
    """One override's value converted to the field's type (strings as from a command line)."""
    if isinstance(value, str) and type(None) in typing.get_args(kind):
        if value.strip().lower() in _NONE_WORDS:
            return None
    try:
        return TypeAdapter(kind, config=ConfigDict(allow_inf_nan=False)).validate_python(value)
    except ValidationError as exc:
        msg = exc.errors()[0]["msg"].lower()
        raise ParamError(f"{name}: {msg}, got {value!r}", field=name) from None


def resolve_scenario(base: Scenario, overrides: dict[str, Any] | None = None) -> Scenario:
    """``base`` with ``overrides`` (name -> value; strings are converted) applied and checked.

    Raises:
        ParamError: naming the unknown, mistyped or out-of-range parameter.
    """
    if not overrides:
        return base
    types = _field_types(type(base))
    names = [f.name for f in fields(base)]
    converted = {}
    for name, value in overrides.items():
        if name not in names:
            close = [n for n in names if n.startswith(str(name)[:4])]
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ParamError(
                f"unknown parameter {name!r} for scenario {base.name!r}{hint}", field=str(name)
            )
        converted[name] = _convert(name, value, types[name])
    return replace(base, **converted)


def _seed(value: Any) -> int:
    try:
        seed = TypeAdapter(int).validate_python(value)
    except ValidationError:
        raise ParamError(f"seed must be a whole number, got {value!r}", field="seed") from None
    if seed < 0:
        raise ParamError(f"seed must be >= 0, got {seed}", field="seed")
    return seed


def _meta(scenario: Scenario, seed: int, overrides: dict[str, Any]) -> dict[str, Any]:
    """Header lines of a simulated log: how to make it again, its rate and its phases."""
    sets = "".join(f" {k}={getattr(scenario, k)}" for k in overrides)
    phases = "; ".join(f"{label} {t0:.6g}-{t1:.6g} s" for label, t0, t1 in scenario.phases())
    return {
        "source": f"dizzy simulate {scenario.name} seed={seed}{sets}",
        "rate_hz": f"{scenario.rate_hz:g}",
        "frame": "udb",
        "scenario": scenario.name,
        "seed": seed,
        "figures": scenario.figures,
        "phases": phases,
    }


def simulate(name: str, *, seed: int = 0, overrides: dict[str, Any] | None = None) -> ImuLog:
    """Simulate scenario ``name`` with its defaults changed by ``overrides``.

    Args:
        name: a key of :data:`SCENARIOS`.
        seed: random seed (noise, jitter); an override ``seed`` takes precedence.
        overrides: parameter name -> value; strings (from a command line) are converted to
            the field's type ("78", "true", "none").

    Returns:
        The log, with truth, and ``meta`` holding ``source``, ``rate_hz``, ``scenario``,
        ``seed``, ``figures`` and ``phases`` (write it with ``dizzy_csv.write(log, path,
        meta=log.meta)``).

    Raises:
        ParamError: unknown scenario (field ``scenario``), unknown or bad parameter (its name).
    """
    if name not in SCENARIOS:
        raise ParamError(
            f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}", field="scenario"
        )
    params = dict(overrides or {})
    seed = _seed(params.pop("seed", seed))
    scenario = resolve_scenario(SCENARIOS[name], params)
    return sim.simulate_rig(
        scenario.rig(),
        scenario.sensors(),
        duration_s=scenario.duration_s(),
        seed=seed,
        meta=_meta(scenario, seed, params),
    )


def scenario_docs() -> dict[str, dict[str, Any]]:
    """name -> {description, figures, duration_s, phases, params} for every scenario.

    ``params`` maps each parameter to {default, type, description}, the scenario's own
    parameters first, then the shared rig and sensor ones.
    """
    return {name: _doc(scenario) for name, scenario in SCENARIOS.items()}


def _doc(scenario: Scenario) -> dict[str, Any]:
    cls = type(scenario)
    docs = attribute_docs(cls)
    own = [n for n in cls.__dict__.get("__annotations__", {}) if n in docs]
    order = own + [f.name for f in fields(scenario) if f.name not in own]
    return {
        "description": inspect.getdoc(cls) or "",
        "figures": scenario.figures,
        "duration_s": scenario.duration_s(),
        "phases": scenario.phases(),
        "params": {
            n: {
                "default": getattr(scenario, n),
                "type": _type_name(_field_types(cls)[n]),
                "description": docs.get(n, ""),
            }
            for n in order
        },
    }


@functools.cache
def attribute_docs(cls: type) -> dict[str, str]:
    """Field name -> attribute docstring (one line), the most derived class's winning.

    pydantic's ``use_attribute_docstrings`` reads only the class's own body, so a field
    redeclared with a scenario-specific default, or inherited from :class:`Scenario`, would
    lose its text there; this walks the MRO instead.
    """
    docs: dict[str, str] = {}
    for base in reversed(cls.__mro__):
        if base is object or not dataclasses.is_dataclass(base):
            continue
        body = ast.parse(textwrap.dedent(inspect.getsource(base))).body[0]
        assert isinstance(body, ast.ClassDef)
        for node, nxt in zip(body.body, body.body[1:], strict=False):
            if (
                isinstance(node, ast.AnnAssign)
                and isinstance(node.target, ast.Name)
                and isinstance(nxt, ast.Expr)
                and isinstance(nxt.value, ast.Constant)
                and isinstance(nxt.value.value, str)
            ):
                docs[node.target.id] = " ".join(inspect.cleandoc(nxt.value.value).split())
    return docs


def _type_name(kind: Any) -> str:
    if kind is bool:
        return "boolean"
    return "number or none" if type(None) in typing.get_args(kind) else "number"


SCENARIOS: dict[str, Scenario] = {
    cls.name: cls() for cls in (DizzySpin, Autocal, Strobe, TiltedTurntable, SpinningDive)
}
"""Every scenario by name, with its default parameters."""
