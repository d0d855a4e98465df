"""Simulated arms on a :class:`~robotest.clock.SimClock`: the 4-DOF arm and the XY gantry.

A move advances the clock by its modelled duration and, on the way, streams joint samples
(``joint_rate_hz``, default 50 Hz of simulated time) into the telemetry and tip positions
(``tip_rate_hz``, default 200 Hz) to the ``tip_listener``: the simulated world turns tip contacts
with a device's glass into touches. Samples lie on a fixed grid of the session clock that carries
on across moves and dwells, plus one exact sample where each move ends. Each move also logs the
command a real controller would get (uArm G-code; Grbl-style G-code for the gantry) and its reply,
so simulated logs look like real ones.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable

from robotest.arm.base import Arm, ArmExchange, ArmTelemetry, JointSample, MoveResult
from robotest.arm.gantry import GANTRY_AXES, GantryGeometry, plan_gantry_move
from robotest.arm.kinematics import JOINT_NAMES, ArmGeometry, inverse
from robotest.arm.trajectory import ArmDynamics, plan_line
from robotest.clock import NS_PER_S, SimClock
from robotest.errors import ArmError
from robotest.geometry import DeskPoint

TipListener = Callable[[int, DeskPoint], None]
Positions = tuple[float, ...]

DEFAULT_HOME = DeskPoint(180.0, 0.0, 80.0)
_MM_PER_M = 1000.0


class _SampleGrid:
    """Sample stamps on a fixed period of the session clock, continuing across calls."""

    def __init__(self, origin_ns: int, period_ns: int) -> None:
        self._period_ns = period_ns
        self._next_ns = origin_ns + period_ns

    def stamps(self, start_ns: int, end_ns: int) -> list[int]:
        """Grid stamps in (start, end], plus ``end`` itself when an interval ends off the grid."""
        stamps: list[int] = []
        while self._next_ns <= end_ns:
            stamps.append(self._next_ns)
            self._next_ns += self._period_ns
        if end_ns > start_ns and (not stamps or stamps[-1] != end_ns):
            stamps.append(end_ns)
        return stamps


class _SampledSimArm(Arm):
    """The clock, sampling grid, telemetry and travel bookkeeping shared by both simulated arms."""

    joint_names: tuple[str, ...]

    def __init__(
        self,
        clock: SimClock,
        tip_listener: TipListener | None,
        home: DeskPoint,
        joint_rate_hz: float,
        tip_rate_hz: float,
    ) -> None:
        if not (joint_rate_hz > 0 and tip_rate_hz > 0):
            raise ArmError(f"sample rates must be > 0 Hz, got joints {joint_rate_hz}, tip {tip_rate_hz}")
        self.telemetry = ArmTelemetry()
        self._clock = clock
        self._tip_listener = tip_listener
        self._tip = home
        self._travel_mm = 0.0
        self._sequence = 0
        self._joint_grid = _SampleGrid(clock.now_ns(), round(NS_PER_S / joint_rate_hz))
        self._tip_grid = _SampleGrid(clock.now_ns(), round(NS_PER_S / tip_rate_hz))

    @abstractmethod
    def _rest_positions(self, tip: DeskPoint) -> Positions:
        """Joint positions holding the tip at ``tip``."""

    # -- the Arm interface ---------------------------------------------------------------------
    def position(self) -> DeskPoint:
        return self._tip

    @property
    def travel_mm(self) -> float:
        return self._travel_mm

    def joint_sample(self) -> JointSample:
        positions = self._rest_positions(self._tip)
        return JointSample(self._clock.now_ns(), self.joint_names, positions, (0.0,) * len(positions))

    def dwell(self, duration_ns: int) -> None:
        if duration_ns < 0:
            raise ArmError(f"dwell needs a duration >= 0 ns, got {duration_ns}")
        tip = self._tip
        rest = self._rest_positions(tip)
        zeros = (0.0,) * len(rest)
        self._run(duration_ns, lambda _t: tip, lambda _t: (rest, zeros))

    # -- shared machinery ----------------------------------------------------------------------
    def _run(
        self,
        duration_ns: int,
        tip_at: Callable[[float], DeskPoint],
        joints_at: Callable[[float], tuple[Positions, Positions]],
    ) -> None:
        """Stream samples over the next ``duration_ns`` of the clock, then advance it."""
        start_ns = self._clock.now_ns()
        end_ns = start_ns + duration_ns
        for stamp in self._tip_grid.stamps(start_ns, end_ns):
            if self._tip_listener is not None:
                self._tip_listener(stamp, tip_at((stamp - start_ns) / NS_PER_S))
        for stamp in self._joint_grid.stamps(start_ns, end_ns):
            positions, velocities = joints_at((stamp - start_ns) / NS_PER_S)
            self.telemetry.joint_samples.append(JointSample(stamp, self.joint_names, positions, velocities))
        self._clock.advance_ns(duration_ns)

    def _log_exchange(self, command: str, start_ns: int, end_ns: int, reply: str) -> None:
        self.telemetry.exchanges.append(ArmExchange(start_ns, "tx", command.encode("ascii")))
        self.telemetry.exchanges.append(ArmExchange(end_ns, "rx", reply.encode("ascii")))

    def _next_sequence(self) -> int:
        self._sequence += 1
        return self._sequence


class SimArm(_SampledSimArm):
    """The simulated 4-DOF arm (uArm Swift Pro geometry by default)."""

    name = "sim"
    joint_names = JOINT_NAMES

    def __init__(
        self,
        clock: SimClock,
        geometry: ArmGeometry | None = None,
        tip_listener: TipListener | None = None,
        home: DeskPoint = DEFAULT_HOME,
        *,
        dynamics: ArmDynamics | None = None,
        joint_rate_hz: float = 50.0,
        tip_rate_hz: float = 200.0,
    ) -> None:
        self.geometry = geometry if geometry is not None else ArmGeometry()
        self.dynamics = dynamics if dynamics is not None else ArmDynamics()
        inverse(self.geometry, home)  # an unreachable home is an ArmError now, not at the first move
        super().__init__(clock, tip_listener, home, joint_rate_hz, tip_rate_hz)

    def _rest_positions(self, tip: DeskPoint) -> Positions:
        return inverse(self.geometry, tip).as_tuple()

    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        start = self._tip
        motion = plan_line(self.geometry, self.dynamics, start, target, speed_mm_s)
        start_ns = self._clock.now_ns()
        duration_ns = motion.duration_ns
        self._run(
            duration_ns,
            motion.tip_at,
            lambda t: (motion.joints_at(t).as_tuple(), motion.joint_velocities_at(t)),
        )
        self._tip = target
        self._travel_mm += motion.length_mm
        seq = self._next_sequence()
        # What the uArm firmware would receive: its own frame has z from the base origin, F in mm/min.
        z_firmware = target.z - self.geometry.base_z_mm
        command = f"#{seq} G1 X{target.x:.2f} Y{target.y:.2f} Z{z_firmware:.2f} F{speed_mm_s * 60:.0f}\n"
        self._log_exchange(command, start_ns, start_ns + duration_ns, f"${seq} ok\n")
        return MoveResult(start, target, duration_ns, motion.length_mm)


class GantryArm(_SampledSimArm):
    """The simulated XY-plane gantry. Joint positions are the axis positions in metres (ROS prismatic)."""

    name = "gantry-sim"
    joint_names = GANTRY_AXES

    def __init__(
        self,
        clock: SimClock,
        gantry: GantryGeometry | None = None,
        tip_listener: TipListener | None = None,
        home: DeskPoint = DEFAULT_HOME,
        *,
        joint_rate_hz: float = 50.0,
        tip_rate_hz: float = 200.0,
    ) -> None:
        self.gantry = gantry if gantry is not None else GantryGeometry()
        self.gantry.check_reachable(home)
        super().__init__(clock, tip_listener, home, joint_rate_hz, tip_rate_hz)

    def _rest_positions(self, tip: DeskPoint) -> Positions:
        return (tip.x / _MM_PER_M, tip.y / _MM_PER_M, tip.z / _MM_PER_M)

    def move_to(self, target: DeskPoint, speed_mm_s: float) -> MoveResult:
        start = self._tip
        motion = plan_gantry_move(self.gantry, start, target, speed_mm_s)
        start_ns = self._clock.now_ns()
        duration_ns = motion.duration_ns

        def joints_at(t: float) -> tuple[Positions, Positions]:
            velocities = motion.velocities_at(t)
            return self._rest_positions(motion.tip_at(t)), tuple(v / _MM_PER_M for v in velocities)

        self._run(duration_ns, motion.tip_at, joints_at)
        self._tip = target
        self._travel_mm += motion.length_mm
        command = f"G0 X{target.x:.2f} Y{target.y:.2f} Z{target.z:.2f} F{speed_mm_s * 60:.0f}\n"
        self._log_exchange(command, start_ns, start_ns + duration_ns, "ok\n")
        return MoveResult(start, target, duration_ns, motion.length_mm)
