"""The live loop: observe, perceive, decide, act, wait for the screen to settle — and log it all.

One :class:`Recorder` drives one session. Each step:

1. the device under test's last settled photo has been perceived (screen, widgets, visual state);
2. special screens are handled visually first: a crash dialog or an app-not-responding dialog is
   logged as an event and closed, the launcher means the app was left and it is relaunched by
   tapping its icon (found by OCR);
3. the strategy decides an operation from the perceived widgets and the stylus position;
4. the arm performs it (the Monkey baseline alone injects it directly), then retreats out of the
   camera's view; the recorder photographs until the screen settles and perceives the result;
5. with a reference device, the same operation in screen coordinates is performed there too, both
   responses are compared, and an operation that changes only the reference is a compatibility bug
   candidate (the paper, section 3.5). Beyond the paper: a widget only the reference shows (a cutout
   hides it on the device under test) is probed with a click on both before the strategy goes on, a
   reference that missed a touch is touched once more, and a reference left a screen ahead is pressed
   back until both agree again;
6. step results with the time of each phase, events, arm bytes and joint states go to the log.

Nothing here reads a device: only photos and the arm's own state.
"""

from __future__ import annotations

import difflib
import math
import signal
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import FrameType

from robotest.arm import motion as motions
from robotest.arm.motion import Motion, MotionParams, Waypoint
from robotest.arm.safety import check, execute
from robotest.camera.base import Frame
from robotest.clock import NS_PER_MS, SimClock
from robotest.errors import ArmError, ConfigError, PerceptionError, RecorderError
from robotest.explore.base import Observation, Strategy
from robotest.explore.operations import Decision, OperationKind, applicable_operations
from robotest.geometry import DeskPoint, ScreenBox, ScreenPoint
from robotest.perception.types import Widget, WidgetKind
from robotest.recorder.eyes import (
    STATUS_BAND,
    Eyes,
    Look,
    ScreenKind,
    region_likeness,
    screen_thumbnail,
    screens_agree,
    thumbnail_likeness,
    unknown_response,
)
from robotest.recorder.occlusion import CameraView
from robotest.recorder.rig import Rig, Station
from robotest.recorder.settle import SettleDetector, SettleParams, SharpnessGate, sharpness
from robotest.recorder.sink import SessionSink, decode_jpeg, encode_jpeg
from robotest.schema import messages as msg

DUT, REF = "dut", "ref"
RETREAT_CLEARANCE_MM = 12.0  # beyond the device body when the arm steps out of the camera's view
RETREAT_HEIGHT_MM = 30.0  # above the glass while the photo is taken
MAX_RETAKES = 2  # photos retaken when one comes out blurred
LIKENESS_SAME_WIDGET = 0.6  # region_likeness above which two devices show the same widget there
RESYNC_AFTER = 2  # steps the mirrored devices may show different screens before the reference is resynced
RESYNC_TRIES = 2  # back presses on the reference per time apart
DIALOG_BUTTONS_BELOW = 0.2  # of the screen height: how far below a dialog's title its buttons may lie
UNCHANGED_BEFORE_FROZEN = 6  # consecutive operations without any response before the app counts as frozen
MAX_ICON_TRIES = 12  # launcher icons tried when the app's label cannot be read on it
APP_LIKENESS = 0.9  # thumbnail likeness of the app's screen reopened to its photo before home was pressed


@dataclass(frozen=True)
class RecordParams:
    """How the loop behaves; the defaults suit the simulated rig and a desktop arm."""

    settle: SettleParams = field(default_factory=SettleParams)
    motion: MotionParams = field(default_factory=MotionParams)
    # Simulated clock only: the modelled time perception and guidance take per step, so a budget of
    # clock seconds means what it means on hardware. A fixed model keeps a seed's session identical.
    think_ns: int = 300 * NS_PER_MS
    max_recoveries_per_step: int = 3
    # Live mirroring: click once, on both devices, each widget only the reference shows (what a cutout or
    # a frame may hide on the device under test) before the strategy goes on.
    probe_reference_only: bool = True

    def __post_init__(self) -> None:
        if self.think_ns < 0:
            raise ConfigError(f"RecordParams.think_ns must be >= 0, got {self.think_ns}")


@dataclass(frozen=True)
class Budget:
    """When the session ends: after ``steps`` operations or ``duration_ns`` of session clock."""

    steps: int | None = None
    duration_ns: int | None = None

    def __post_init__(self) -> None:
        if (self.steps is None) == (self.duration_ns is None):
            raise ConfigError("give exactly one budget: a number of steps or a duration")
        if self.steps is not None and self.steps < 1:
            raise ConfigError(f"the step budget must be >= 1, got {self.steps}")
        if self.duration_ns is not None and self.duration_ns <= 0:
            raise ConfigError(f"the duration budget must be > 0 s, got {self.duration_ns / 1e9} s")


@dataclass
class Progress:
    """Running totals, reported after every step and returned at the end."""

    steps: int = 0
    screens: set[str] = field(default_factory=set)
    crashes: int = 0
    compat_candidates: int = 0
    travel_mm: float = 0.0  # the device under test's exploration (see Recorder._act)
    arm_travel_mm: float = 0.0  # everything the stylus moved, swings between devices included
    events: int = 0
    elapsed_ns: int = 0
    interrupted: bool = False


@dataclass(frozen=True)
class RecordSummary:
    path: Path
    steps: int
    screens: int
    crashes: int
    compat_candidates: int
    travel_mm: float
    arm_travel_mm: float
    events: int
    clock_s: float
    wall_s: float
    interrupted: bool


@dataclass
class _StationState:
    station: Station
    eyes: Eyes
    look: Look | None = None
    travel_mm: float = 0.0
    unchanged_streak: int = 0
    view: CameraView | None = None  # the camera's pose in the arm's frame, once the screen was seen
    sharpness: SharpnessGate = field(default_factory=SharpnessGate)
    rest: DeskPoint | None = None  # where the arm was when it last left this device


@dataclass(frozen=True)
class _ActResult:
    arm_ns: int
    path_mm: float
    refused: str  # "" when the operation was performed


class Recorder:
    """Runs a session on a rig with a strategy, writing everything to a :class:`SessionSink`."""

    def __init__(
        self,
        rig: Rig,
        strategy: Strategy,
        sink: SessionSink,
        app_label: str,
        params: RecordParams | None = None,
        eyes_factory: Callable[[Station], Eyes] | None = None,
    ) -> None:
        if strategy.arm_kind == "none" and DUT not in rig.monkey_doors:
            raise RecorderError(
                f"strategy {strategy.name!r} injects events directly into the device, which only the "
                "simulated rig allows (it is the intrusive Monkey baseline); use an arm-driven strategy"
            )
        self.rig = rig
        self.strategy = strategy
        self.sink = sink
        self.app_label = app_label
        self.params = params or RecordParams()
        make_eyes = eyes_factory or (lambda station: Eyes(station.camera_calibration))
        self.states = {role: _StationState(st, make_eyes(st)) for role, st in rig.stations.items()}
        self.progress = Progress()
        self._stop_requested = False
        self._last_changed: bool | None = None
        self._probed: set[tuple[str, int, int]] = set()  # (screen, coarse x, coarse y) of probed widgets
        self._apart_steps = 0  # consecutive steps the two devices showed different screens
        self._arm_station: str | None = None  # the device the arm last operated on
        self._started_ns = rig.clock.now_ns()

    # ------------------------------------------------------------------ the session

    def run(self, budget: Budget, on_step: Callable[[Progress], None] | None = None) -> Progress:
        """Explore until the budget is spent or a stop is requested (Ctrl-C, SIGTERM)."""
        for role, state in self.states.items():
            self._observe(role, step=0)
            if self.strategy.arm_kind != "none":
                self._clear_first_view(state)
        for state in self.states.values():
            self._learn_launcher(state)
        step = 0
        while not self._stop_requested and not self._spent(budget, step):
            step += 1
            self._step(step)
            self.progress.steps = step
            self.progress.elapsed_ns = self.rig.clock.now_ns() - self._started_ns
            if on_step is not None:
                on_step(self.progress)
        self.progress.interrupted = self._stop_requested
        return self.progress

    def _clear_first_view(self, state: _StationState) -> None:
        """Calibrating the other device may have left the arm in this camera's picture: step out of
        it and look again. Where no way out is found from the parking pose, the first photo stands
        (the first operation's retreat clears the view)."""
        try:
            moved = self._retreat(state)
        except ArmError as err:
            self._event(self.rig.clock.now_ns(), 0, "view_not_cleared", str(err), role=state.station.role)
            return
        if moved > 0:
            self._observe(state.station.role, step=0)

    def request_stop(self) -> None:
        """Finish the current step, then end the session (safe from a signal handler)."""
        self._stop_requested = True

    def _spent(self, budget: Budget, step: int) -> bool:
        if budget.steps is not None:
            return step >= budget.steps
        assert budget.duration_ns is not None
        return self.rig.clock.now_ns() - self._started_ns >= budget.duration_ns

    # ------------------------------------------------------------------ one step

    def _step(self, step: int) -> None:
        dut = self.states[DUT]
        for state in self.states.values():
            for _ in range(self.params.max_recoveries_per_step):
                if not self._recover_if_needed(step, state):
                    break
        in_sync = self._mirror_in_sync(step)
        before = self._require_look(dut)
        guidance_start = time.perf_counter_ns()
        reference_only = self._reference_only_widgets(before) if in_sync else ()
        decision = self._probe(before, reference_only)
        strategy_name = msg.PROBE_STRATEGY
        if decision is None:
            decision = self.strategy.decide(self._observation(step, dut, before, reference_only))
            strategy_name = self.strategy.name
        guidance_ns = time.perf_counter_ns() - guidance_start
        self._think()
        self.sink.operation(
            self.rig.clock.now_ns(), step, decision, strategy_name, _appearance(before, decision)
        )
        if decision.strategy_state.get("target_missing"):
            target = decision.target.text if decision.target else ""
            self._event(
                self.rig.clock.now_ns(),
                step,
                "target_missing",
                f"the recorded target {target!r} is not on this screen; done at the recorded coordinates",
                source_step=decision.strategy_state.get("source_step"),
            )
        dut_changed, _ = self._perform(step, DUT, decision, guidance_ns)
        if REF in self.states:
            ref_changed, ref_regions = self._perform(step, REF, decision, 0)
            if not in_sync:
                self._event(
                    self.rig.clock.now_ns(),
                    step,
                    "mirror_out_of_sync",
                    "the two devices showed different screens before this operation; responses not compared",
                )
            elif dut_changed is None or ref_changed is None:
                self._event(
                    self.rig.clock.now_ns(),
                    step,
                    "mirror_not_compared",
                    "a photo of one device showed no screen, or showed it elsewhere than the photo "
                    "before; its response is unknown",
                )
            else:
                self._classify_mirror(step, decision, dut_changed, ref_changed, ref_regions)
        self._last_changed = dut_changed
        self._log_arm()

    def _perform(
        self, step: int, role: str, decision: Decision, guidance_ns: int
    ) -> tuple[bool | None, tuple[ScreenBox, ...]]:
        """Do ``decision`` on one device, photograph its response and log the step: whether it changed
        (None when the screen was lost in a photo or found elsewhere, so nobody can tell), and where."""
        state = self.states[role]
        before = self._require_look(state)
        act = self._act(state, decision, step)
        response_start = self.rig.clock.now_ns()
        after, photo_ns = self._observe(role, step)
        response_ns = self.rig.clock.now_ns() - response_start - photo_ns
        comparison = state.eyes.compare(before, after)
        changed = comparison.changed and not act.refused
        state.unchanged_streak = 0 if changed else state.unchanged_streak + 1
        if role == DUT and after.fingerprint:
            self.progress.screens.add(after.fingerprint)
        outcome = act.refused or ("changed" if changed else "no_change")
        unknown = unknown_response(before.detection, after.detection)
        outcome = unknown or outcome
        record = msg.StepResult(
            self.rig.clock.now_ns(),
            step,
            str(decision.kind),
            changed,
            comparison.similarity,
            before.fingerprint,
            after.fingerprint,
            state.travel_mm,
            photo_ns,
            after.perception_ns,
            guidance_ns,
            act.arm_ns,
            max(0, response_ns),
            outcome,
        )
        self.sink.step(role, record)
        if role == DUT:
            self.progress.travel_mm = state.travel_mm
        return (None if unknown else changed), comparison.changed_regions

    def _classify_mirror(
        self,
        step: int,
        decision: Decision,
        dut_changed: bool,
        ref_changed: bool,
        ref_regions: tuple[ScreenBox, ...],
    ) -> None:
        """Both responded or neither: normal (the latter a non-operable widget). Only the reference: the
        device under test failed to respond — a compatibility bug candidate (paper, section 3.5)."""
        if dut_changed == ref_changed:
            return
        dut_look = self._require_look(self.states[DUT])
        ref_look = self._require_look(self.states[REF])
        now = self.rig.clock.now_ns()
        if ref_changed:
            self.progress.compat_candidates += 1
            self._event(
                now,
                step,
                "compat_candidate",
                f"{decision.kind} at ({decision.point.x:.3f}, {decision.point.y:.3f}) changed the reference "
                "screen but not the device under test",
                operation=str(decision.kind),
                x=decision.point.x,
                y=decision.point.y,
                target_text=decision.target.text if decision.target else "",
                target_id=decision.target.widget_id if decision.target else "",
                dut_frame_ns=dut_look.frame.stamp_ns,
                ref_frame_ns=ref_look.frame.stamp_ns,
                ref_changed_regions=[[round(v, 4) for v in (r.x0, r.y0, r.x1, r.y1)] for r in ref_regions],
            )
            # Bring the reference back to the screen the device under test still shows.
            self._perform_recovery(step, REF, Decision(OperationKind.BACK, motions.NavigationLayout().back))
        else:
            # The reference may have missed the touch (a response later than the window): once more there.
            ref_before = ref_look
            self._perform_recovery(step, REF, decision)
            retried = self.states[REF].eyes.compare(ref_before, self._require_look(self.states[REF]))
            self._event(
                now,
                step,
                "dut_only_response",
                f"{decision.kind} changed the device under test but not the reference"
                + (" (it did when repeated there)" if retried.changed else ", not even when repeated"),
                operation=str(decision.kind),
                x=decision.point.x,
                y=decision.point.y,
                reference_responded_to_repeat=retried.changed,
            )

    def _mirror_in_sync(self, step: int) -> bool:
        """Whether both devices show the same screen. After ``RESYNC_AFTER`` steps apart, the reference
        is pressed back (once a step, ``RESYNC_TRIES`` times at most until they agree again): it is
        usually a screen ahead, after an operation that only it, or it differently, responded to."""
        if REF not in self.states:
            return True
        ref = self.states[REF]
        if screens_agree(self._require_look(self.states[DUT]), self._require_look(ref)):
            self._apart_steps = 0
            return True
        self._apart_steps += 1
        tries = self._apart_steps - RESYNC_AFTER
        if not 0 <= tries < RESYNC_TRIES:
            return False
        self._perform_recovery(step, REF, Decision(OperationKind.BACK, motions.NavigationLayout().back))
        agree = screens_agree(self._require_look(self.states[DUT]), self._require_look(ref))
        self._event(
            self.rig.clock.now_ns(),
            step,
            "mirror_resync",
            "pressed back on the reference, "
            + ("now both show the same screen" if agree else "the screens still differ"),
            agree=agree,
        )
        if agree:
            self._apart_steps = 0
        return agree

    # ------------------------------------------------------------------ special screens

    def _recover_if_needed(self, step: int, state: _StationState) -> bool:
        """Handle a crash dialog, an ANR dialog, the launcher or a frozen app; True if something was done."""
        look = self._require_look(state)
        now = self.rig.clock.now_ns()
        role = state.station.role
        if look.kind is ScreenKind.CRASH_DIALOG:
            self.progress.crashes += 1
            self._event(now, step, "crash", look.kind_evidence, role=role, frame_ns=look.frame.stamp_ns)
            return self._tap_text(step, role, look, ("close app", "ok", "close")) or self._tap_dialog_button(
                step, role, look
            )
        if look.kind is ScreenKind.ANR_DIALOG:
            self._event(now, step, "anr", look.kind_evidence, role=role, frame_ns=look.frame.stamp_ns)
            return self._tap_text(step, role, look, ("wait", "close app", "ok")) or self._tap_dialog_button(
                step, role, look
            )
        if look.kind is ScreenKind.LAUNCHER:
            self._event(now, step, "app_left", "the launcher is showing", role=role)
            if self._tap_text(step, role, look, (self.app_label.lower(),)):
                self._event(self.rig.clock.now_ns(), step, "app_relaunched", self.app_label, role=role)
                return True
            icon = state.eyes.launcher_icon
            if icon is not None:  # the label was misread this time: the icon is where it was at the start
                self._perform_recovery(step, role, Decision(OperationKind.CLICK, icon))
                self._event(self.rig.clock.now_ns(), step, "app_relaunched", self.app_label, role=role)
                return True
            raise RecorderError(
                f"the launcher is showing but no icon labelled {self.app_label!r} was found on it; "
                "check the app label (--app-label) or place the app's icon on the first launcher page"
            )
        if state.unchanged_streak >= UNCHANGED_BEFORE_FROZEN:
            return self._probe_frozen(step, state, look)
        if not look.detection.found:
            self._event(now, step, "screen_lost", "the screen was not found in the photo", role=role)
        return False

    def _learn_launcher(self, state: _StationState) -> None:
        """Press home once before exploring, to learn what this device's launcher looks like, and
        relaunch the app from it. A device without a home key (an HMI panel) stays as it is: its
        launcher is then recognised by the generic look of labelled icons."""
        role = state.station.role
        if self.strategy.arm_kind == "none":
            return  # the Monkey baseline has no arm to press with; it keeps the generic recognition
        app = self._require_look(state)
        self._perform_recovery(0, role, Decision(OperationKind.HOME, motions.NavigationLayout().home))
        home = self._require_look(state)
        if not state.eyes.compare(app, home).changed:
            return
        label = self.app_label.lower()
        icon = _widget_reading(home.widgets, (label,))
        if icon is not None:
            state.eyes.learn_launcher(home, icon.box.center)
            how = "pressed home to learn the launcher"
            if not self._tap_text(0, role, home, (label,)):
                raise RecorderError(f"the launcher of {role!r} shows no icon labelled {self.app_label!r}")
        else:
            # OCR did not read the label: the app's icon is the one that brings its screen back
            icon = self._find_app_icon(state, app, home)
            if icon is None:
                raise RecorderError(
                    f"on the launcher of {role!r} no icon is labelled {self.app_label!r} as read, and "
                    f"none of its {MAX_ICON_TRIES} most central icons reopened the app; check the app "
                    "label (--app-label), the lighting on the screen, or place the app's icon on the "
                    "first launcher page"
                )
            state.eyes.learn_launcher(home, icon.box.center)
            how = "pressed home to learn the launcher; its label unread, the app's icon was found by trying"
        self._event(self.rig.clock.now_ns(), 0, "launcher_learned", how, role=role)

    def _find_app_icon(self, state: _StationState, app: Look, home: Look) -> Widget | None:
        """Tap the launcher's icons, the most central first, until one opens a screen that looks
        like the app's as photographed before home was pressed; after another, press home again.
        Leaves the app open when it returns the icon."""
        if app.rectified is None:
            return None
        role = state.station.role
        wanted = screen_thumbnail(app.rectified)
        # an icon may be read as a glyph ("5") and its label as a word: any widget may be the way in
        icons = [w for w in home.widgets if w.box.y0 > STATUS_BAND]
        icons.sort(key=lambda w: math.hypot(w.box.center.x - 0.5, w.box.center.y - 0.5))
        for icon in icons[:MAX_ICON_TRIES]:
            self._perform_recovery(0, role, Decision(OperationKind.CLICK, icon.box.center, None, icon))
            opened = self._require_look(state)
            if opened.rectified is not None:
                likeness = thumbnail_likeness(wanted, screen_thumbnail(opened.rectified))
                if likeness >= APP_LIKENESS:
                    return icon
            if state.eyes.compare(home, opened).changed:
                self._perform_recovery(0, role, Decision(OperationKind.HOME, motions.NavigationLayout().home))
        return None

    def _probe_frozen(self, step: int, state: _StationState, look: Look) -> bool:
        """Many operations in a row changed nothing: a dead end, or a frozen app? Back tells them apart —
        a live app answers it; a frozen one is left through home and relaunched from the launcher."""
        state.unchanged_streak = 0
        role = state.station.role
        back = Decision(OperationKind.BACK, motions.NavigationLayout().back)
        self._perform_recovery(step, role, back)
        if state.eyes.compare(look, self._require_look(state)).changed:
            return True
        self._event(
            self.rig.clock.now_ns(),
            step,
            "frozen",
            f"no response to {UNCHANGED_BEFORE_FROZEN} operations in a row, nor to back",
            role=role,
            frame_ns=look.frame.stamp_ns,
        )
        home = Decision(OperationKind.HOME, motions.NavigationLayout().home)
        return self._perform_recovery(step, role, home)

    def _tap_text(self, step: int, role: str, look: Look, texts: tuple[str, ...]) -> bool:
        """Tap the widget reading one of ``texts`` (in order of preference; OCR may misread a letter)."""
        widget = _widget_reading(look.widgets, texts)
        if widget is None:
            return False
        return self._perform_recovery(
            step, role, Decision(OperationKind.CLICK, widget.box.center, None, widget)
        )

    def _tap_dialog_button(self, step: int, role: str, look: Look) -> bool:
        """The dialog's buttons were misread: tap the lowest thing just below its title, where a dialog's
        buttons are (for a crash dialog the only one, to close the app) — not as far as the nav bar."""
        title = next((w for w in look.widgets if w.text == look.kind_evidence), None)
        if title is None:
            return False
        below = [w for w in look.widgets if title.box.y1 <= w.box.y0 <= title.box.y1 + DIALOG_BUTTONS_BELOW]
        if not below:
            return False
        button = max(below, key=lambda w: w.box.y1)
        return self._perform_recovery(
            step, role, Decision(OperationKind.CLICK, button.box.center, None, button)
        )

    def _perform_recovery(self, step: int, role: str, decision: Decision) -> bool:
        """A recovery operation: logged like any operation (strategy "recovery"), then observed."""
        decision = replace(decision, strategy_state={"recovery": True, "role": role})
        self.sink.operation(self.rig.clock.now_ns(), step, decision, msg.RECOVERY_STRATEGY)
        state = self.states[role]
        act = self._act(state, decision, step)
        self._observe(role, step)
        return not act.refused

    # ------------------------------------------------------------------ acting

    def _act(self, state: _StationState, decision: Decision, step: int) -> _ActResult:
        if self.strategy.arm_kind == "none" and decision.strategy_state.get("recovery") is None:
            return self._inject(state, decision)
        start_ns = self.rig.clock.now_ns()
        role = state.station.role
        path = 0.0
        try:
            for index, motion in enumerate(self._motions(state, decision, step)):
                remaining: Motion | None = motion
                if index == 0 and self._arm_station not in (None, role) and state.rest is not None:
                    # Mirroring: the swing over from the other device is the rig's, not this device's
                    # exploration; the device is charged the straight move from where the arm left it.
                    self._check_whole(motion)  # refused as a whole before the arm moves at all
                    arrival, remaining = _split_arrival(motion)
                    self.progress.arm_travel_mm += self._execute(arrival)
                    path += state.rest.distance_to(arrival.waypoints[0].point)
                if remaining is not None:
                    moved = self._execute(remaining)
                    self.progress.arm_travel_mm += moved
                    path += moved
                self._arm_station = role
            retreat = self._retreat(state)
            self.progress.arm_travel_mm += retreat
            path += retreat
        except ArmError as err:  # includes SafetyError: refused before moving
            self._event(self.rig.clock.now_ns(), step, "operation_refused", str(err), role=role)
            return _ActResult(self.rig.clock.now_ns() - start_ns, path, "refused")
        state.travel_mm += path
        state.rest = self.rig.arm.position()
        return _ActResult(self.rig.clock.now_ns() - start_ns, path, "")

    def _check_whole(self, motion: Motion) -> None:
        if self.rig.envelope is not None:
            start, envelope = self.rig.arm.position(), self.rig.envelope
            check(envelope, _with_transit(start, motion, envelope.radius_range_mm[0]), start)

    def _execute(self, motion: Motion) -> float:
        if self.rig.envelope is not None:
            motion = _with_transit(self.rig.arm.position(), motion, self.rig.envelope.radius_range_mm[0])
            return execute(self.rig.arm, motion, self.rig.envelope).path_mm
        path = 0.0
        for waypoint in motion.waypoints:
            path += self.rig.arm.move_to(waypoint.point, waypoint.speed_mm_s).path_mm
            if waypoint.dwell_ns:
                self.rig.arm.dwell(waypoint.dwell_ns)
        return path

    def _motions(self, state: _StationState, decision: Decision, step: int) -> Iterator[Motion]:
        mapping, params = state.station.screen_map, self.params.motion
        kind = decision.kind
        if kind is OperationKind.CLICK:
            yield motions.click(mapping, params, decision.point)
        elif kind is OperationKind.DOUBLE_CLICK:
            yield motions.double_click(mapping, params, decision.point)
        elif kind is OperationKind.LONG_CLICK:
            yield motions.long_click(mapping, params, decision.point)
        elif kind is OperationKind.SLIDE:
            yield motions.slide(mapping, params, decision.point, decision.end or decision.point)
        elif kind is OperationKind.SCROLL:
            end = decision.end or decision.point
            yield motions.scroll(mapping, params, "up" if end.y < decision.point.y else "down")
        elif kind is OperationKind.BACK:
            yield motions.back(mapping, params, motions.NavigationLayout(back=decision.point))
        elif kind is OperationKind.HOME:
            yield motions.home(mapping, params, motions.NavigationLayout(home=decision.point))
        elif kind is OperationKind.INPUT:
            yield from motions.input_text(
                mapping, params, decision.point, decision.text, self._key_locator(state, step)
            )
        else:
            raise RecorderError(f"operation {kind} has no motion")

    def _key_locator(self, state: _StationState, step: int) -> Callable[[str], ScreenPoint | None]:
        """Finds soft-keyboard keys by OCR, on a photo taken after the field tap."""
        keys: dict[str, ScreenPoint] = {}
        looked = False

        def locate(char: str) -> ScreenPoint | None:
            nonlocal looked
            if not looked:
                self._retreat(state)
                look, _ = self._observe(state.station.role, step)
                for widget in look.widgets:
                    if widget.kind is WidgetKind.KEY or len(widget.text) == 1:
                        keys.setdefault(widget.text.strip().lower(), widget.box.center)
                    if widget.text.strip().lower() in ("space", "␣"):
                        keys[" "] = widget.box.center
                looked = True
            return keys.get(char.lower())

        return locate

    def _retreat(self, state: _StationState) -> float:
        """Move the stylus off the device by the shortest way that keeps the whole arm out of the
        screen's picture, so the next photo shows all of the screen. Where the camera's pose is known,
        the arm's links are projected into the photo; otherwise the line from the arm's base to the
        resting point (the arm seen from above) must stay off the device."""
        tip = self.rig.arm.position()
        surface = state.station.surface
        view = self._camera_view(state)
        if not surface.over_body(tip) and not self._hides(view, tip):
            return 0.0
        glass_z = state.station.screen_map.glass_z_mm
        candidates = _resting_points(tip, surface.over_body, glass_z + RETREAT_HEIGHT_MM, view is None)
        for rest in candidates:
            if self._hides(view, rest):
                continue
            waypoint = Waypoint(rest, self.params.motion.travel_speed_mm_s, contact=False)
            try:
                return self._execute(Motion("retreat", (waypoint,)))
            except ArmError:  # out of reach or of the envelope: try the next way out
                continue
        raise ArmError(f"no way off device {state.station.role!r} from {tip} keeps the arm out of the photo")

    def _camera_view(self, state: _StationState) -> CameraView | None:
        if state.view is None and state.look is not None and self.rig.arm_links is not None:
            station = state.station
            state.view = CameraView.solve(
                state.look.detection, station.screen_map, station.camera_calibration
            )
        return state.view

    def _hides(self, view: CameraView | None, tip: DeskPoint) -> bool:
        if view is None or self.rig.arm_links is None:
            return False
        try:
            return view.hides_screen(self.rig.arm_links(tip))
        except ArmError:  # a pose the arm cannot take hides nothing: it will be refused when tried
            return False

    def _inject(self, state: _StationState, decision: Decision) -> _ActResult:
        """INTRUSIVE: the Monkey baseline's events go straight into the device (no arm, no travel)."""
        door = self.rig.monkey_doors[state.station.role]
        start_ns = self.rig.clock.now_ns()
        p = decision.point
        if decision.kind is OperationKind.SCROLL and decision.end is not None:
            door.swipe(p.x, p.y, decision.end.x, decision.end.y)
        elif decision.kind in (OperationKind.BACK, OperationKind.HOME):
            door.key("back" if decision.kind is OperationKind.BACK else "home")
        else:
            door.tap(p.x, p.y, str(decision.kind))
        return _ActResult(self.rig.clock.now_ns() - start_ns, 0.0, "")

    # ------------------------------------------------------------------ observing

    def _observe(self, role: str, step: int) -> tuple[Look, int]:
        """Photograph ``role`` until its screen settles; perceive the settled photo. Every photo is logged.

        Returns the look and the clock time spent photographing (exposures, not the waits between)."""
        state = self.states[role]
        params = self.params.settle
        region = _screen_region(state.look)
        detector = SettleDetector(params, region)
        clock = self.rig.clock
        clock.sleep_ns(params.min_wait_ns)
        deadline = clock.now_ns() + params.timeout_ns
        exposures: list[int] = []
        while True:
            frame, logged = self._shoot(state, exposures)
            settled = detector.feed(frame.image, frame.stamp_ns)
            if settled or clock.now_ns() >= deadline:
                break
            clock.sleep_ns(params.interval_ns)
        if not settled:
            timeout_s = params.timeout_ns / 1e9
            self._event(
                clock.now_ns(),
                step,
                "not_settled",
                f"the screen kept changing for {timeout_s:.1f} s",
                role=role,
            )
        for _ in range(MAX_RETAKES):  # a shaken or defocused photo would read as a changed screen
            if state.sharpness.acceptable(sharpness(frame.image, region)):
                break
            frame, logged = self._shoot(state, exposures)
        state.sharpness.remember(sharpness(frame.image, region))
        # Perceive the photo as logged (JPEG), so that the analyzer re-perceiving the log sees the same.
        as_logged = frame if frame.encoded == logged else Frame(decode_jpeg(logged), frame.stamp_ns, logged)
        look = self._perceive(state, as_logged)
        state.look = look
        self.sink.detection(role, frame.stamp_ns, look.detection)
        self.sink.widgets(role, frame.stamp_ns, look.widgets, look.fingerprint)
        self._log_truth(role, frame.stamp_ns)
        return look, sum(exposures)

    def _shoot(self, state: _StationState, exposures: list[int]) -> tuple[Frame, bytes]:
        """One photo and its JPEG as logged; its exposure time is appended to ``exposures``."""
        start = self.rig.clock.now_ns()
        frame = state.station.camera.capture()
        exposures.append(self.rig.clock.now_ns() - start)
        return frame, self.sink.frame(state.station.role, frame, state.station.camera_calibration)

    def _perceive(self, state: _StationState, frame: Frame) -> Look:
        try:
            look = state.eyes.look(frame)
            if look.error:
                self._event(
                    frame.stamp_ns,
                    self.progress.steps,
                    "perception_error",
                    look.error,
                    role=state.station.role,
                )
            return look
        except PerceptionError as err:  # a bad photo must not end the session: log it, go on blind
            self._event(
                frame.stamp_ns, self.progress.steps, "perception_error", str(err), role=state.station.role
            )
            return Look.blind(frame, str(err))

    def _reference_only_widgets(self, dut_look: Look) -> tuple[Widget, ...]:
        """Widgets the reference device shows where the device under test shows nothing alike: what a
        cutout or a frame may hide. Offered to the strategy too, so that the operations a person would
        try on the reference are tried on both devices (the paper generates operations on the device
        under test only, which can never reach a widget it cannot see)."""
        if REF not in self.states:
            return ()
        ref_look = self._require_look(self.states[REF])
        if ref_look.rectified is None or dut_look.rectified is None:
            return ()
        return tuple(
            w
            for w in ref_look.widgets
            if not any(_counterpart(w, d) for d in dut_look.widgets)
            # OCR may read one word differently on each device: only a place that looks different counts
            and region_likeness(ref_look.rectified, dut_look.rectified, w.box) < LIKENESS_SAME_WIDGET
        )

    def _probe(self, dut_look: Look, reference_only: tuple[Widget, ...]) -> Decision | None:
        """A click on the first reference-only widget not yet probed on this screen, if any.

        The paper's operations come from what the device under test shows, so a widget its cutout hides
        entirely is reached only by chance; the reference shows where it is. Each widget is probed once
        per screen, and never in the status bar (the system's, not the app's)."""
        if not self.params.probe_reference_only or self.strategy.arm_kind == "none":
            return None
        for widget in reference_only:
            centre = widget.box.center
            if centre.y <= STATUS_BAND or not applicable_operations(widget.kind):
                continue
            key = (dut_look.fingerprint, round(centre.x * 20), round(centre.y * 40))
            if key in self._probed:
                continue
            self._probed.add(key)
            state = {"probe": "reference_only", "target_kind": str(widget.kind)}
            return Decision(OperationKind.CLICK, centre, None, widget, strategy_state=state)
        return None

    def _observation(
        self, step: int, state: _StationState, look: Look, extra: tuple[Widget, ...] = ()
    ) -> Observation:
        width_mm, height_mm = state.station.screen_map.scale_mm
        tip = state.station.screen_map.to_screen(self.rig.arm.position())
        on_screen = -0.05 <= tip.x <= 1.05 and -0.05 <= tip.y <= 1.05
        widgets = look.widgets + extra if self.strategy.needs_perception else ()
        return Observation(
            step,
            widgets,
            look.fingerprint,
            height_mm / width_mm,
            tip if on_screen else None,
            self._last_changed,
        )

    def _require_look(self, state: _StationState) -> Look:
        if state.look is None:
            raise RecorderError(f"no photo of {state.station.role!r} yet")
        return state.look

    def _think(self) -> None:
        if isinstance(self.rig.clock, SimClock):
            self.rig.clock.advance_ns(self.params.think_ns)

    # ------------------------------------------------------------------ logging

    def _event(self, stamp_ns: int, step: int, kind: str, message: str, **data: object) -> None:
        self.progress.events += 1
        self.sink.event(stamp_ns, step, kind, message, **data)

    def _log_arm(self) -> None:
        telemetry = self.rig.arm.telemetry
        self.sink.arm(telemetry.drain_exchanges(), telemetry.drain_joint_samples())

    def _log_truth(self, role: str, stamp_ns: int) -> None:
        if self.rig.truth is None:
            return
        for topic, record in self.rig.truth.records(role, stamp_ns):
            self.sink.raw(topic, record, stamp_ns)


TRANSIT_RADIUS_MARGIN_MM = 15.0
TRANSIT_STEP_DEG = 5.0


def _with_transit(start: DeskPoint, motion: Motion, min_radius_mm: float) -> Motion:
    """Prefix ``motion`` with an arc around the arm's base when the straight approach to its first
    waypoint would pass too close to the base (from one device to the other): an arm swings across,
    like a person's hand, at the radius and height of the ends."""
    end = motion.waypoints[0].point
    if _segment_distance_to_base(start, end) >= min_radius_mm + TRANSIT_RADIUS_MARGIN_MM:
        return motion
    r0, r1 = math.hypot(start.x, start.y), math.hypot(end.x, end.y)
    a0, a1 = math.atan2(start.y, start.x), math.atan2(end.y, end.x)
    sweep = math.degrees(abs(a1 - a0))
    count = max(2, math.ceil(sweep / TRANSIT_STEP_DEG))
    z = max(start.z, end.z) + 20.0  # over whatever lies between
    radius_floor = min_radius_mm + TRANSIT_RADIUS_MARGIN_MM
    arc = []
    for i in range(1, count):
        u = i / count
        radius = max(radius_floor, r0 + (r1 - r0) * u)
        angle = a0 + (a1 - a0) * u
        arc.append(
            Waypoint(
                DeskPoint(radius * math.cos(angle), radius * math.sin(angle), z),
                motion.waypoints[0].speed_mm_s,
                contact=False,
            )
        )
    return Motion(motion.operation, (*arc, *motion.waypoints))


def _split_arrival(motion: Motion) -> tuple[Motion, Motion | None]:
    """The move to a motion's first waypoint, and the rest of the motion from there (if any)."""
    first, *rest = motion.waypoints
    return Motion(motion.operation, (first,)), Motion(motion.operation, tuple(rest)) if rest else None


def _segment_distance_to_base(a: DeskPoint, b: DeskPoint) -> float:
    """Distance in the desk plane from the arm's yaw axis (the origin) to the segment a-b."""
    dx, dy = b.x - a.x, b.y - a.y
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, -(a.x * dx + a.y * dy) / length2))
    return math.hypot(a.x + dx * t, a.y + dy * t)


def _widget_reading(widgets: tuple[Widget, ...], texts: tuple[str, ...]) -> Widget | None:
    """The widget whose text is (close to) the first of ``texts`` found."""
    for wanted in texts:
        readings = {w.text.strip().lower(): w for w in widgets if w.text.strip()}
        match = difflib.get_close_matches(wanted, list(readings), n=1, cutoff=0.8)
        if match:
            return readings[match[0]]
    return None


def _counterpart(reference: Widget, candidate: Widget) -> bool:
    """Whether ``candidate`` (on the device under test) is the same widget as ``reference``."""
    if reference.box.iou(candidate.box) >= 0.3:
        return True
    near = reference.box.center
    return bool(reference.text) and reference.text == candidate.text and candidate.box.contains(near)


def _screen_region(look: Look | None) -> tuple[int, int, int, int] | None:
    """Where the screen was in the last photo, a little enlarged (lens distortion is small there)."""
    if look is None or not look.detection.found:
        return None
    xs = [c[0] for c in look.detection.corners_px]
    ys = [c[1] for c in look.detection.corners_px]
    pad = 0.04 * max(max(xs) - min(xs), max(ys) - min(ys))
    return (int(min(xs) - pad), int(min(ys) - pad), int(max(xs) + pad), int(max(ys) + pad))


def _resting_points(
    tip: DeskPoint, over_body: Callable[[DeskPoint], bool], z: float, base_line_clear: bool
) -> list[DeskPoint]:
    """Points just off the device around ``tip`` (and farther out, for an arm that would still hide the
    screen), nearest first; with ``base_line_clear``, only those whose line to the arm's base (the desk
    origin) stays off the device."""
    candidates: list[tuple[float, DeskPoint]] = []
    for index in range(24):
        angle = 2 * math.pi * index / 24
        ux, uy = math.cos(angle), math.sin(angle)
        distance = 0.0
        while over_body(DeskPoint(tip.x + ux * distance, tip.y + uy * distance, z)) and distance < 400.0:
            distance += 2.0
        for extra in (RETREAT_CLEARANCE_MM, 2 * RETREAT_CLEARANCE_MM, 4 * RETREAT_CLEARANCE_MM):
            rest = DeskPoint(tip.x + ux * (distance + extra), tip.y + uy * (distance + extra), z)
            if base_line_clear and _crosses(rest, over_body):
                continue
            candidates.append((distance + extra, rest))
    candidates.sort(key=lambda c: c[0])
    return [rest for _, rest in candidates]


def _crosses(rest: DeskPoint, over_body: Callable[[DeskPoint], bool]) -> bool:
    samples = max(2, int(math.hypot(rest.x, rest.y) / 2.0))
    return any(
        over_body(DeskPoint(rest.x * i / samples, rest.y * i / samples, rest.z)) for i in range(samples)
    )


def _appearance(look: Look, decision: Decision) -> bytes:
    """A JPEG crop of the target widget, so a replay can re-anchor on a slightly different screen."""
    if decision.target is None or look.rectified is None:
        return b""
    h, w = look.rectified.shape[:2]
    box = decision.target.box
    x0, y0 = max(0, int(box.x0 * w)), max(0, int(box.y0 * h))
    x1, y1 = min(w, math.ceil(box.x1 * w)), min(h, math.ceil(box.y1 * h))
    if x1 - x0 < 2 or y1 - y0 < 2:
        return b""
    return encode_jpeg(look.rectified[y0:y1, x0:x1], quality=85)


@contextmanager
def stop_on_signals(recorder: Recorder) -> Iterator[None]:
    """Ctrl-C or SIGTERM finishes the current step, then the session ends and the log is finalised."""

    def handler(signum: int, frame: FrameType | None) -> None:
        recorder.request_stop()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def summary_of(progress: Progress, path: Path, wall_s: float) -> RecordSummary:
    return RecordSummary(
        path,
        progress.steps,
        len(progress.screens),
        progress.crashes,
        progress.compat_candidates,
        progress.travel_mm,
        progress.arm_travel_mm,
        progress.events,
        progress.elapsed_ns / 1e9,
        wall_s,
        progress.interrupted,
    )


__all__ = ["Budget", "Progress", "RecordParams", "RecordSummary", "Recorder", "stop_on_signals", "summary_of"]
