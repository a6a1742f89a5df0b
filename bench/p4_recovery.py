"""P4: recovery — ``kill -9`` (and a hang) of a component process → ACTIVE and data again.

Processes mode, one ``demo.battery`` component publishing ``p4_battery/level`` at 20 Hz,
restart policy ``on-failure`` with no backoff, in **both discovery ranges**: the default
(multicast) and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``. An *outside subscriber* (its
own context in this process, created before the Launcher, default transport) watches the
topic. Each round: a fresh Launcher is started — the **cold start**: from before the
Launcher is made until ``start()`` returns (ACTIVE) and until the outside subscriber has
the first message (data) — then the component's process is SIGKILLed a few times, each
time measuring until ``status()`` reports it ACTIVE in a new process and until the outside
subscriber has a message again. Last, the process is SIGSTOPped (a hang): measured from
the supervisor's SIGKILL (the detection itself takes ``hang_timeout``, reported apart).

Goals: each of kill → ACTIVE, kill → data, hang → ACTIVE, hang → data ≤ 1.5× the same
measure on a cold start (medians), per range; and kill → data ≤ 3× a bare rclpy publisher
process's spawn → first message at the same subscriber (best of five spawns).

Top-level ``ratio``: the largest of the ratios against the cold start (goal 1.5); the
ratios against the bare publisher (goal 3) are in ``extra``, and ``met`` covers both.

Warm spare (``launch.spare``): every range is measured with the spare on (the goal
figures) and off, in the same run. A kill is a crash of a settled system, not a crash
loop: with the spare on, each kill waits (up to 30 s) until the launcher has a ready spare
that has been on the graph for :data:`SPARE_AGE` s; with it off, ``--settle`` s (default
4) after the previous recovery. Where the time goes: every component process appends its
start-up steps to ``$SUGARCOAT_SPAWN_TRACE`` (``sugarcoat.launch.executable.trace``), the
supervisor's history has the exit, the spawn (with the spare's age) and the recovery's
steps; the notes give the medians from the kill (hang: from the supervisor's kill) to
each step, and go → ACTIVE / → data per kill with the spare's age.

Controls (raw rclpy only, same subscriber): the bare publisher killed with SIGKILL and
spawned again (spawn → first message), and the ``std_srvs/Trigger`` server of
``shared/notes/p4-recovery.md`` (first start / after SIGKILL → first answer).

    python -m bench.p4_recovery [--quick] [--settle S]
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from bench.common import BenchResult, emit, isolate_ros, parse_args, stats

__all__ = ["main"]

NAME = "p4_battery"
_REPO = Path(__file__).resolve().parents[1]
RANGES = {"default": "", "LOCALHOST": "LOCALHOST"}
#: a message arriving this soon after a kill is one in flight from the dead process
_IN_FLIGHT = 0.1
#: the steps of a recovery, in order: (label, where it is read)
STEPS = ("exit seen", "spawn/go", "main", "rclpy.init", "node built", "configured",
         "get_state answered", "Monitor reached", "ACTIVE", "data")
#: seconds a spare has been on the graph before a kill (Fast DDS has discovered it by then)
SPARE_AGE = 3.5
#: the measures of one mode (spare on / off)
KEYS = ("cold_active", "cold_data", "kill_active", "kill_data", "hang_active", "hang_data",
        "hang_detect")


_OBSERVER = r"""
import sys, time, rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32
rclpy.init()
node = Node("p4_outside_observer")
qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
def got(topic):
    sys.stdout.write(f"{topic} {time.monotonic()}\n"); sys.stdout.flush()
for topic in sys.argv[1:]:
    node.create_subscription(Float32, topic, lambda _m, t=topic: got(t), qos)
print("ready", flush=True)
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


class Observer:
    """The outside subscriber: a raw rclpy process with the middleware's defaults (this
    process's transport profile is not its), reporting arrival times (CLOCK_MONOTONIC is
    the same in every process) on its stdout."""

    def __init__(self, topics: list[str], env: dict[str, str]) -> None:
        self.last: dict[str, float] = {}
        self._cv = threading.Condition()
        self.proc = subprocess.Popen(  # noqa: S603
            [sys.executable, "-c", _OBSERVER, *topics], env=env, stdout=subprocess.PIPE,
            text=True)
        assert self.proc.stdout is not None
        if self.proc.stdout.readline().strip() != "ready":
            raise RuntimeError("the observer did not start")
        self._th = threading.Thread(target=self._read, daemon=True)
        self._th.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            topic, _, t = line.strip().partition(" ")
            with self._cv:
                self.last[topic] = float(t)
                self._cv.notify_all()

    def wait_after(self, topic: str, t: float, timeout: float = 20.0) -> float | None:
        """Arrival time of the first message on ``topic`` after ``t``, or None."""
        deadline = time.monotonic() + timeout
        with self._cv:
            while self.last.get(topic, -1.0) <= t:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cv.wait(left)
            return self.last[topic]

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def _wait_active(la: Any, old: int | None, since: float, limit: float = 30.0) -> float | None:
    """When the launcher confirmed the new process ACTIVE (its ``get_state`` answer: the
    component's own heartbeat saying ACTIVE comes earlier and does not count). Waits on
    the backend's recovery event (no polling: the launcher shares this process's CPU)."""
    deadline = time.monotonic() + limit
    while True:
        back = la.backend.wait_recovered(NAME, since, max(0.0, deadline - time.monotonic()))
        if back is None:
            return None
        info = la.status()[NAME]
        if info.lifecycle_state == "active" and info.pid not in (None, old):
            return back
        since = back  # a recovery of an older incarnation: wait for the next one


def _round(tag: str, kills: int, obs: Observer, out: dict[str, list[Any]],
           notes: list[str], spare: bool = True, settle: float = 4.0) -> bool:
    from sugarcoat.launch import Launcher, RestartPolicy
    from sugarcoat.launch.description import ComponentSpec

    topic = f"/{NAME}/level"
    spec = ComponentSpec(name=NAME, component_type="sugarcoat.demo.battery:BatterySimulator",
                         outputs=[{"name": f"{NAME}/level", "msg_type": "Float32"}],
                         config={"loop_rate": 20.0})
    t0 = time.monotonic()
    la = Launcher(activation_timeout=60.0, name=f"p4_{tag}", hang_timeout=1.0,
                  transport=os.environ.get("P4_TRANSPORT", "auto"),
                  spare=spare,
                  restart_policy=RestartPolicy("on-failure", max_restarts=100, backoff=0.0))
    try:
        la.add_pkg([spec], multiprocessing=True)
        la.start()
        out["cold_active"].append(time.monotonic() - t0)
        got = obs.wait_after(topic, t0)
        if got is None:
            notes.append(f"round {tag}: no data after the cold start")
            return False
        out["cold_data"].append(got - t0)
        for k in range(kills + 1):
            hang = k == kills
            info = la.status()[NAME]
            old = info.pid
            if info.lifecycle_state != "active" or not old:
                notes.append(f"round {tag}: not ACTIVE before {'hang' if hang else 'kill'}"
                             f" {k}: {info}")
                return False
            spares = la.backend.supervisor.spares
            if spares is not None:  # a settled system: a spare on the graph for a while
                limit = time.monotonic() + 30.0
                while not spares.pids(ready_only=True, min_age=SPARE_AGE) and \
                        time.monotonic() < limit:
                    time.sleep(0.02)
            else:
                time.sleep(settle)
            ready = spares.pids(ready_only=True) if spares is not None else []
            if hang:  # hang detection is armed by a heartbeat of this incarnation
                child = la.backend.supervisor.children[NAME]
                hb = la.backend.driver.heartbeat
                limit = time.monotonic() + 20.0
                while hb(NAME).count <= child.hb_spawn and time.monotonic() < limit:
                    time.sleep(0.01)
            t1 = time.monotonic()
            if hang:
                os.kill(old, signal.SIGSTOP)
            else:
                os.kill(old, signal.SIGKILL)
            active = _wait_active(la, old, t1)
            if active is None:
                notes.append(f"round {tag}: not ACTIVE again after {'hang' if hang else 'kill'}"
                             f": {_history(la, t1)}")
                return False
            if hang:
                hist = la.backend.supervisor.children[NAME].history
                ends = [h["t"] for h in hist if h["event"] == "exit" and h["hung"] and h["t"] > t1]
                if not ends:
                    notes.append(f"round {tag}: the hang was not detected as one")
                    return False
                detected = ends[0]
                out["hang_detect"].append(detected - t1)
                t1 = detected
            data = obs.wait_after(topic, t1 + _IN_FLIGHT)
            if data is None:
                notes.append(f"round {tag}: no data again after {'hang' if hang else 'kill'}")
                return False
            key = "hang" if hang else "kill"
            out[f"{key}_active"].append(active - t1)
            out[f"{key}_data"].append(data - t1)
            new = la.status()[NAME].pid
            out["via_spare"].append(1.0 if new in ready else 0.0)
            out[f"{key}_steps"].append(_steps(la, new, t1, active, data))
            spawn = [h for h in la.backend.supervisor.children[NAME].history
                     if h["event"] == "spawn" and h["pid"] == new]
            if spawn and spawn[-1].get("spare"):
                go = spawn[-1]["t"]
                out["go"].append([round(spawn[-1]["spare_age"] or 0.0, 2),
                                  round(active - go, 3), round(data - go, 3)])
    finally:
        la.stop()
    return True


def _spawn_trace(pid: int | None) -> dict[str, float]:
    """The start-up steps ``pid`` wrote to ``$SUGARCOAT_SPAWN_TRACE`` (the first of each)."""
    out: dict[str, float] = {}
    path = os.environ.get("SUGARCOAT_SPAWN_TRACE")
    if not path or not os.path.exists(path):
        return out
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == str(pid):
            out.setdefault(parts[1], float(parts[2]))
    return out


def _steps(la: Any, pid: int | None, t1: float, active: float, data: float) -> list[float]:
    """Seconds from ``t1`` to each of :data:`STEPS` for the process ``pid`` (nan: not
    seen)."""
    hist = [h for h in la.backend.supervisor.children[NAME].history if h["t"] >= t1]

    def first(event: str) -> float:
        return next((h["t"] for h in hist if h["event"] == event), float("nan"))

    own = _spawn_trace(pid)
    at = [first("exit"), first("spawn"), own.get("main", float("nan")),
          own.get("init", float("nan")), own.get("built", float("nan")),
          own.get("configured", float("nan")), first("answered"), first("reached"),
          active, data]
    return [round(x - t1, 4) for x in at]


def _steps_note(rows: list[list[float]]) -> str:
    import math

    cols = []
    for i, label in enumerate(STEPS):
        xs = [r[i] for r in rows if not math.isnan(r[i])]
        cols.append(f"{label} {_med(xs):.3f}" if xs else f"{label} –")
    return ", ".join(cols)


def _history(la: Any, since: float) -> str:
    """What the supervisor did since ``since`` (for a failure note)."""
    child = la.backend.supervisor.children[NAME]
    events = [{k: (round(v - since, 3) if k == "t" else v) for k, v in h.items()}
              for h in child.history if h["t"] >= since]
    return f"{events}; status {la.status()[NAME]}; heartbeat {la.backend.driver.heartbeat(NAME)}"


_PUB = r"""
import ctypes, signal
ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float32
rclpy.init()
node = Node("p4_raw_publisher")
pub = node.create_publisher(Float32, "p4_raw/level", 10)
node.create_timer(0.05, lambda: pub.publish(Float32(data=1.0)))
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


def raw_publisher(obs: Observer, times: int, sig: int, env: dict[str, str]) -> list[float]:
    """Bare rclpy publisher processes: spawn → first message at ``obs`` (s), each one
    ended with ``sig`` (SIGINT: a clean end; SIGKILL: the next one replaces a dead peer)."""
    out: list[float] = []
    for _ in range(times):
        t0 = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-c", _PUB], env=env)  # noqa: S603
        try:
            got = obs.wait_after("/p4_raw/level", t0 + (_IN_FLIGHT if out else 0.0))
            if got is not None:
                out.append(got - t0)
        finally:
            proc.send_signal(sig)
            try:
                proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        time.sleep(0.3)
    return out


_SERVER = r"""
import ctypes, signal
ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)
import rclpy
from rclpy.node import Node
from std_srvs.srv import Trigger
rclpy.init()
node = Node("p4_raw_server")
def cb(req, resp):
    resp.success = True
    return resp
node.create_service(Trigger, "p4_raw/trigger", cb)
rclpy.spin(node)
"""


_CLIENT = r"""
import json, subprocess, sys, threading, time, rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_srvs.srv import Trigger
rclpy.init()
node = Node("p4_raw_client")
cli = node.create_client(Trigger, "p4_raw/trigger")
ex = SingleThreadedExecutor(); ex.add_node(node)
threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.05) for _ in iter(int, 1)],
                 daemon=True).start()
out = []
for _ in range(int(sys.argv[2])):
    t0 = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-c", sys.argv[1]])
    deadline = t0 + 20.0
    got = None
    while time.monotonic() < deadline:
        if not cli.service_is_ready():
            time.sleep(0.005)
            continue
        done = threading.Event()
        fut = cli.call_async(Trigger.Request())
        fut.add_done_callback(lambda _f, d=done: d.set())
        if done.wait(0.1):
            got = time.monotonic() - t0
            break
        cli.remove_pending_request(fut)
    out.append(got)  # None: no answer within 20 s
    proc.kill(); proc.wait()
print(json.dumps(out), flush=True)
"""


def raw_respawn(times: int, env: dict[str, str]) -> list[float | None]:
    """Raw rclpy (the notes' control): a client process spawns a ``Trigger`` server,
    [first start, restart after SIGKILL, ...] → first answer (s; None: none in 20 s)."""
    proc = subprocess.run([sys.executable, "-c", _CLIENT, _SERVER, str(times)],  # noqa: S603
                          env=env, capture_output=True, text=True, timeout=30 + 25 * times,
                          check=False)
    try:
        return [None if x is None else float(x)
                for x in json.loads(proc.stdout.strip().splitlines()[-1])]
    except (ValueError, IndexError, TypeError):
        return []


def _fmt(xs: list[float] | list[float | None]) -> str:
    return ", ".join("none in 20 s" if x is None else f"{x:.2f}" for x in xs)


def _med(xs: list[float]) -> float:
    return stats(xs).median if xs else float("nan")


def _ratios(out: dict[str, list[Any]]) -> dict[str, float]:
    return {
        "kill_active": _med(out["kill_active"]) / _med(out["cold_active"]),
        "kill_data": _med(out["kill_data"]) / _med(out["cold_data"]),
        "hang_active": _med(out["hang_active"]) / _med(out["cold_active"]),
        "hang_data": _med(out["hang_data"]) / _med(out["cold_data"]),
    }


def _mode_notes(label: str, mode: str, out: dict[str, list[Any]], best: float) -> list[str]:
    ratios = _ratios(out)
    vs_raw = _med(out["kill_data"]) / best
    lines = [
        f"[{label}, spare {mode}] cold: ACTIVE {_fmt(out['cold_active'])} s, data "
        f"{_fmt(out['cold_data'])} s; kill → ACTIVE {_fmt(out['kill_active'])} s, → data "
        f"{_fmt(out['kill_data'])} s; hang (from the supervisor's kill; detected after "
        f"{_fmt(out['hang_detect'])} s) → ACTIVE {_fmt(out['hang_active'])} s, → data "
        f"{_fmt(out['hang_data'])} s; ratios vs cold start: "
        + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items())
        + f"; kill → data vs the bare publisher's best spawn: {vs_raw:.2f}",
        f"[{label}, spare {mode}] respawns through a warm spare: "
        f"{int(sum(out['via_spare']))} of {len(out['via_spare'])}; medians from the kill to "
        f"each step: kill: {_steps_note(out['kill_steps'])} s; hang (from the supervisor's "
        f"kill): {_steps_note(out['hang_steps'])} s",
    ]
    if out["go"]:
        lines.append(f"[{label}, spare {mode}] per respawn through the spare (age s, go → "
                     "ACTIVE s, go → data s): " + "; ".join(
                         f"{a:.1f}, {b:.3f}, {c:.3f}" for a, b, c in out["go"]))
    return lines


def measure_range(label: str, rounds: int, kills: int, raw_n: int,
                  notes: list[str], settle: float = 4.0,
                  modes: tuple[str, ...] = ("on", "off")) -> tuple[dict[str, Any], bool]:
    """All measures in one discovery range, in this process; (figures, correct).

    ``modes``: the warm spare ``on`` (the goal figures, top-level keys) and/or ``off``
    (under ``"spare_off"``). The observer and the raw controls run in their own processes
    with the environment as it is (the middleware's defaults), like the launcher's own
    participant.
    """
    if RANGES[label]:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = RANGES[label]
    else:
        os.environ.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    plain = dict(os.environ)
    obs = Observer([f"/{NAME}/level", "/p4_raw/level"], plain)
    outs: dict[str, dict[str, list[Any]]] = {
        m: {k: [] for k in (*KEYS, "via_spare", "kill_steps", "hang_steps", "go")}
        for m in modes}
    if "SUGARCOAT_SPAWN_TRACE" not in os.environ:
        fd, trace = tempfile.mkstemp(prefix="p4-spawn-", suffix=".txt")
        os.close(fd)
        os.environ["SUGARCOAT_SPAWN_TRACE"] = trace
    ok = True
    try:
        for mode in modes:
            for r in range(rounds):
                ok = _round(f"{label}_{mode}_{r}", kills, obs, outs[mode], notes,
                            spare=mode == "on", settle=settle) and ok
        raw_clean = raw_publisher(obs, raw_n, signal.SIGINT, plain)
        raw_killed = raw_publisher(obs, raw_n, signal.SIGKILL, plain)
        raw_srv = raw_respawn(raw_n, plain)
    finally:
        obs.close()
        if os.environ.get("SUGARCOAT_SPAWN_TRACE", "").startswith(tempfile.gettempdir()):
            Path(os.environ.pop("SUGARCOAT_SPAWN_TRACE")).unlink(missing_ok=True)
    best = min(raw_clean) if raw_clean else float("nan")
    main_mode = modes[0]
    out = outs[main_mode]
    fig: dict[str, Any] = {k: v for k, v in out.items()}
    fig.update(raw_publisher_spawn=raw_clean, raw_publisher_after_kill=raw_killed[1:],
               raw_service_first=raw_srv[:1], raw_service_after_kill=raw_srv[1:],
               spare=main_mode)
    fig["ratios"] = _ratios(out)
    fig["kill_data_vs_raw_publisher"] = _med(out["kill_data"]) / best
    if "off" in outs and main_mode != "off":
        off = dict(outs["off"])
        off["ratios"] = _ratios(off)
        off["kill_data_vs_raw_publisher"] = _med(off["kill_data"]) / best
        fig["spare_off"] = off
    for mode in modes:
        notes.extend(_mode_notes(label, mode, outs[mode], best))
    notes.append(
        f"[{label}] raw rclpy: publisher spawn → first message {_fmt(raw_clean)} s (best "
        f"{best:.2f}); after SIGKILL of the previous {_fmt(raw_killed[1:])} s; Trigger server "
        f"first answer {_fmt(raw_srv[:1])} s, after SIGKILL {_fmt(raw_srv[1:])} s")
    return fig, ok and all(len(o[k]) for o in outs.values() for k in KEYS)


def _range_in_child(label: str, quick: bool, settle: float
                    ) -> tuple[dict[str, Any], list[str], bool]:
    """Run :func:`measure_range` in a fresh interpreter (one transport profile each)."""
    rounds, kills, raw_n = (1, 2, 3) if quick else (5, 3, 5)
    code = ("import json, sys\nfrom bench.p4_recovery import measure_range\nnotes = []\n"
            f"fig, ok = measure_range({label!r}, {rounds}, {kills}, {raw_n}, notes, "
            f"settle={settle!r})\n"
            "print('P4JSON ' + json.dumps({'fig': fig, 'notes': notes, 'ok': ok}))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,  # noqa: S603
                          timeout=900, check=False, cwd=str(_REPO))
    for line in proc.stdout.splitlines():
        if line.startswith("P4JSON "):
            data = json.loads(line[7:])
            return data["fig"], data["notes"], bool(data["ok"])
    tail = (proc.stdout[-1500:] + proc.stderr[-1500:]).strip().replace("\n", " | ")
    return {}, [f"[{label}] the measurement failed (exit {proc.returncode}): {tail}"], False


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv, extra=lambda p: p.add_argument(
        "--settle", type=float, default=4.0,
        help="spare off: seconds after a recovery before the next kill (default 4)"))
    isolate_ros()
    notes: list[str] = []
    figs: dict[str, Any] = {}
    ok = True
    for label in RANGES:
        fig, more, good = _range_in_child(label, args.quick, args.settle)
        notes.extend(more)
        ok = ok and good and bool(fig)
        if fig:
            figs[label] = fig
    if not figs:
        print("\n".join(notes))
        return 1
    vs_cold = [v for f in figs.values() for v in f["ratios"].values()]
    vs_raw = [f["kill_data_vs_raw_publisher"] for f in figs.values()]
    ratio = max(vs_cold)
    kill_all = [x for f in figs.values() for x in f["kill_active"]]
    cold_all = [x for f in figs.values() for x in f["cold_active"]]
    s_o, s_b = stats(kill_all), stats(cold_all)
    res = BenchResult(
        id="P4", what="recovery: kill -9 / hang of a component process → ACTIVE and data again",
        command="python -m bench.p4_recovery" + (" --quick" if args.quick else ""),
        unit="s", ours={"median": s_o.median, "p99": s_o.p99, "n": s_o.n},
        baseline={"median": s_b.median, "p99": s_b.p99, "n": s_b.n}, ratio=ratio,
        goal="kill/hang → ACTIVE and → data ≤ 1.5× the cold start, both discovery ranges "
             "(ratio: the largest); kill → data ≤ 3× a bare rclpy publisher's spawn",
        met=bool(ratio <= 1.5 and max(vs_raw) <= 3.0),
        correct=ok, notes=notes, quick=args.quick,
        extra={"ranges": figs, "ratio_vs_raw_publisher": max(vs_raw),
               "load": os.getloadavg()},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
