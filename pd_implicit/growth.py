"""Crack growth: one implicit solve per step, the crack a polyline that cuts bonds (no remeshing).

A run (``pd-implicit grow``, the scene's ``[growth]`` table, ``shared/interface.md`` "Crack growth"):

1. solve the scene as given (step 0) and compute every tip's fracture parameters;
2. each step, every growing tip gets a straight segment of length ``increment`` (fatigue: scaled, below) along
   its kink direction -- the maximum hoop stress criterion (Erdogan & Sih 1963, :func:`kink_angle_deg`) from
   ``K_I, K_II`` when the membrane part of J dominates the tip (``|J_membrane| >= |J_plate|``), from its bending
   analogue with ``K1, K2`` otherwise -- so that each crack becomes a polyline of straight segments (a segment
   straight on, within :data:`COLLINEAR`, extends the newest one instead).  Its interior vertices lie on another
   segment and are not tips (:func:`pd_implicit.post.fracture.joined_ends`);
3. solve again (the grids rebuilt near the new segments only, :mod:`pd_implicit.core.regrid`; warm-started from the
   previous step, the pd-sa hierarchy of the previous step reused while it keeps CG within :data:`REBUILD_FACTOR`
   times the iterations it took when built; the held check only when a new segment comes near the outline, a hole or
   another crack, :func:`needs_held_check`) and compute the parameters at the new tips.

Means are over the tip's valid domains (``domains_valid``: the disc inside the plate, no other crack end in
it); a tip with none stops (``domains_do_not_fit``).

Ends of a tip: it reaches the plate's edge (``edge``) or a hole (``hole``: the segment is cut at the rim); its
segment meets another crack or another tip's new segment (``joined``: cut at the meeting point; two tips whose
new ends come within half an increment of each other meet at the midpoint); its equivalent factor is not
positive (``closed``) or reaches ``k_c`` (``k_c``: the whole run stops, the critical load factor ``k_c / K_eq``
is reported every step); its crack reaches ``final_length`` (``final_length``).  A geometry that leaves a piece
of the plate unheld (:func:`pd_implicit.core.modes.check_held`) is not solved: the run stops there and the
rows of that step say so (``separated``).

Fatigue (``paris``): ``da/dN = C dK_eq^m`` with ``dK_eq = delta K_eq``.  The tip with the largest ``dK_eq``
advances by ``increment``, each other tip by ``increment (dK_i / dK_max)^m`` (the same number of cycles); the
cycles of a step are the trapezoidal rule of ``da / (C dK^m)`` on the leading tip between the solves before and
after the step (the explicit rule at a step after which the tip has no factor).

``K_eq`` (``k_eq``): ``hoop`` (default) the hoop-stress intensity at the kink angle,
``cos(t/2) [K_I cos^2(t/2) - 1.5 K_II sin t]`` (``K_I`` at ``t = 0``); ``energy`` ``sqrt(E J_membrane / h)`` or
``sqrt(E h^3 J_plate / (12 pi))`` (K3 included); ``opening`` ``K_I`` or ``K1``.  In the units of the dominant
block's factors: ``K_I`` (stress sqrt(length)) for a membrane tip, ``K1`` (moment intensity) for a plate tip.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import InputError, SceneError
from .geometry import clip_params
from .io.growth_output import CSV_COLUMNS  # noqa: F401  (re-exported: the columns of growth.csv)
from .scene import Crack, Scene

__all__ = ["CSV_COLUMNS", "GrowthRun", "grow", "kink_angle_deg", "k_eq"]

#: a reused pd-sa hierarchy is rebuilt at the next step once CG needs more than this times the iterations it took
#: on the step it was built for
REBUILD_FACTOR = 1.5
#: two tips whose new ends come closer than this fraction of the increment meet
MEET_FRACTION = 0.5


def kink_angle_deg(k_open: float, k_shear: float) -> float:
    """The maximum hoop stress direction (:func:`pd_implicit.post.fracture.kink_angle_deg`)."""
    from .post.fracture import kink_angle_deg as k

    return k(k_open, k_shear)


def k_eq(kind: str, k_open: float, k_shear: float, theta_deg: float, J: float, factor: float) -> float:
    """The equivalent intensity factor (module docstring); ``J`` the dominant block's J, ``factor`` its
    ``K^2 = factor J`` (``E / h`` membrane, ``E h^3 / (12 pi)`` plate)."""
    if kind == "opening":
        return float(k_open)
    if kind == "energy":
        return math.copysign(math.sqrt(factor * abs(J)), J)
    t = math.radians(theta_deg)
    c = math.cos(t / 2)
    return float(c * (k_open * c * c - 1.5 * k_shear * math.sin(t)))


@dataclass
class Tip:
    """A growing end: ``crack`` (index of its polyline), ``end`` (0: the polyline's first vertex, 1: its last)."""
    crack: int
    end: int
    status: str = "ok"
    note: str = ""
    #: the fracture parameters of the latest solve at this tip (means over the valid domains), or None
    last: dict | None = None


@dataclass
class GrowthRun:
    """The state of a run: the polylines (lists of [x, y]), the tips, the cumulative cycles, the last step solved."""
    polylines: list
    tips: list
    step: int = 0
    cycles: float = 0.0
    stopped: str = ""
    history: list = field(default_factory=list)     # one dict per step: symmetry, timings, iterations, ...

    def segments(self) -> tuple[Crack, ...]:
        out = []
        for pl in self.polylines:
            for a, b in zip(pl[:-1], pl[1:]):
                out.append(Crack(start=(float(a[0]), float(a[1])), end=(float(b[0]), float(b[1]))))
        return tuple(out)

    def vertex(self, tip: Tip) -> np.ndarray:
        pl = self.polylines[tip.crack]
        return np.asarray(pl[-1] if tip.end else pl[0], dtype=float)

    def direction(self, tip: Tip) -> np.ndarray:
        pl = self.polylines[tip.crack]
        a, b = (pl[-2], pl[-1]) if tip.end else (pl[1], pl[0])
        d = np.subtract(b, a)
        return d / np.linalg.norm(d)

    def straight_length(self, tip: Tip) -> float:
        """The length of the tip's newest (straight) segment."""
        pl = self.polylines[tip.crack]
        a, b = (pl[-2], pl[-1]) if tip.end else (pl[1], pl[0])
        return float(math.hypot(b[0] - a[0], b[1] - a[1]))

    def length(self, k: int, scene: Scene) -> float:
        """The polyline's length inside the plate."""
        W, L = scene.plate.width, scene.plate.length
        tot = 0.0
        for a, b in zip(self.polylines[k][:-1], self.polylines[k][1:]):
            t = clip_params(a[0], a[1], b[0], b[1], -W / 2, W / 2, -L / 2, L / 2)
            if t is not None:
                tot += (t[1] - t[0]) * math.hypot(b[0] - a[0], b[1] - a[1])
        return tot

    def to_json(self) -> dict:
        return {"polylines": self.polylines, "step": self.step, "cycles": self.cycles, "stopped": self.stopped,
                "tips": [{"crack": t.crack, "end": t.end, "status": t.status, "note": t.note, "last": t.last}
                         for t in self.tips], "history": self.history}

    @classmethod
    def from_json(cls, d: dict) -> "GrowthRun":
        return cls(polylines=d["polylines"], step=int(d["step"]), cycles=float(d["cycles"]), stopped=d["stopped"],
                   tips=[Tip(**t) for t in d["tips"]], history=list(d.get("history", [])))


def initial_run(scene: Scene) -> GrowthRun:
    """Each crack of the scene a polyline of one segment; a tip at each end inside the plate and not in a hole."""
    from .post.fracture import crack_tips

    polylines = [[list(c.start), list(c.end)] for c in scene.cracks]
    run = GrowthRun(polylines=polylines, tips=[])
    arr = np.array([[*c.start, *c.end] for c in scene.cracks], dtype=float)
    found = crack_tips(arr, scene.plate.width, scene.plate.length, [h.region for h in scene.holes])
    for p, _ in found:
        for k, pl in enumerate(polylines):
            for e, v in ((0, pl[0]), (1, pl[-1])):
                if math.hypot(v[0] - p[0], v[1] - p[1]) <= 1e-9 * max(scene.plate.width, scene.plate.length):
                    run.tips.append(Tip(crack=k, end=e))
    if not run.tips:
        raise SceneError("crack", "no crack end lies inside the plate (away from holes): there is no tip to grow")
    return run


def _tip_params(result, run: GrowthRun, scene: Scene) -> None:
    """Each ok tip's ``last``: the means over its valid domains of the fracture parameters of ``result``, the block
    that dominates, the kink angle and K_eq; a tip with no valid domain stops."""
    scale = max(scene.plate.width, scene.plate.length)
    mat, h = scene.material, scene.plate.thickness
    dx = scene.discretization.spacing
    for tip in run.tips:
        if tip.status != "ok":
            continue
        x = run.vertex(tip)
        match = [t for t in result.fracture if math.hypot(t.tip[0] - x[0], t.tip[1] - x[1]) <= 1e-9 * scale]
        if not match:
            tip.status, tip.note, tip.last = "no_tip", "the solve found no crack tip here", None
            continue
        t = match[0]
        ok = [i for i, v in enumerate(t.domains_valid) if v]
        # the domains inside the newest straight segment: a domain that holds the kink behind the tip mixes the
        # old crack's field into the factors (measured, docs/growth.md); the smallest valid one when none fits
        straight = run.straight_length(tip)
        inside = [i for i in ok if t.domains[i][1] * dx <= straight * (1 + 1e-9)]
        kinked = bool(ok) and not inside
        if kinked:
            ok = [min(ok, key=lambda i: t.domains[i][1])]
        else:
            ok = inside
        if not ok:
            tip.status = "domains_do_not_fit"
            tip.note = (f"no fracture domain fits at ({x[0]:.4g}, {x[1]:.4g}): every disc of radius r_out reaches the "
                        "plate's edge or another crack end")
            tip.last = None
            continue

        def mean(key):
            vals = getattr(t, key)
            return float(np.mean([vals[i] for i in ok])) if vals else 0.0

        d = {k: mean(k) for k in ("K_I", "K_II", "K1", "K2", "K3", "J_plate", "J_membrane")}
        membrane = abs(d["J_membrane"]) >= abs(d["J_plate"])
        k1, k2 = (d["K_I"], d["K_II"]) if membrane else (d["K1"], d["K2"])
        th = kink_angle_deg(k1, k2)
        J, factor = ((d["J_membrane"], mat.E / h) if membrane else (d["J_plate"], mat.E * h**3 / (12 * math.pi)))
        d.update(basis="membrane" if membrane else "plate", kink_angle_deg=th,
                 domains_used=[list(t.domains[i]) for i in ok], kink_in_domain=kinked,
                 K_eq=k_eq(scene.growth.k_eq, k1, k2, th, J, factor), direction=list(t.direction))
        tip.last = d


def _segment_hit(p, q, a, b):
    """The parameter s in (0, 1] along p->q where it meets the segment a-b (None: it does not)."""
    r, s_ = np.subtract(q, p), np.subtract(b, a)
    den = r[0] * s_[1] - r[1] * s_[0]
    if abs(den) < 1e-300:
        return None
    ap = np.subtract(a, p)
    t = (ap[0] * s_[1] - ap[1] * s_[0]) / den
    u = (ap[0] * r[1] - ap[1] * r[0]) / den
    if 1e-9 < t <= 1.0 and -1e-12 <= u <= 1.0 + 1e-12:
        return float(t)
    return None


def _advance(run: GrowthRun, scene: Scene, moves: dict) -> None:
    """Append the new segments ``moves`` = {tip index: (new end, status, note)}, clipped at the plate's edge, a
    hole's rim, another crack; two tips whose new ends nearly meet join."""
    W, L = scene.plate.width, scene.plate.length
    inc = scene.growth.increment
    ends = {}
    for i, (q, status, note) in moves.items():
        tip = run.tips[i]
        p = run.vertex(tip)
        q = np.asarray(q, dtype=float)
        s_hit, why = 1.0, (status, note)
        t = clip_params(p[0], p[1], q[0], q[1], -W / 2, W / 2, -L / 2, L / 2)
        if t is not None and t[1] < 1.0:
            s_hit, why = t[1], ("edge", "the tip reached the plate's edge")
        for k, hole in enumerate(scene.holes):
            s = _hole_hit(hole.region, p, q)
            if s is not None and s < s_hit:
                s_hit, why = s, ("hole", f"the tip reached the rim of hole[{k}]")
        tol = 1e-9 * max(W, L)
        others = [(a, b) for m, pl in enumerate(run.polylines) for a, b in zip(pl[:-1], pl[1:])
                  if not (m == tip.crack and min(math.dist(b, p), math.dist(a, p)) <= tol)]
        others += [(run.vertex(run.tips[j]), e) for j, (e, _) in ends.items()]
        for a, b in others:
            s = _segment_hit(p, q, a, b)
            if s is not None and s < s_hit:
                s_hit, why = s, ("joined", "the tip ran into another crack")
        ends[i] = (p + s_hit * (q - p), why)
    # two tips whose new ends nearly meet: both to the midpoint
    keys = list(ends)
    for a_ in range(len(keys)):
        for b_ in range(a_ + 1, len(keys)):
            i, j = keys[a_], keys[b_]
            if ends[i][1][0] != "ok" or ends[j][1][0] != "ok":
                continue
            if np.linalg.norm(ends[i][0] - ends[j][0]) < MEET_FRACTION * inc:
                mid = 0.5 * (ends[i][0] + ends[j][0])
                ends[i] = (mid, ("joined", f"met tip {j}"))
                ends[j] = (mid, ("joined", f"met tip {i}"))
    for i, (e, (status, note)) in ends.items():
        tip = run.tips[i]
        pl = run.polylines[tip.crack]
        new = [float(e[0]), float(e[1])]
        if _collinear(run, tip, e):          # straight on: the newest segment is extended (no joint)
            pl[-1 if tip.end else 0] = new
        elif tip.end:
            pl.append(new)
        else:
            pl.insert(0, new)
        if status != "ok":
            tip.status, tip.note = status, note


#: a new segment whose direction differs from the newest one's by less than this (radians) extends it
COLLINEAR = 1e-9


def _collinear(run: GrowthRun, tip: Tip, e) -> bool:
    p = run.vertex(tip)
    step = np.asarray(e, dtype=float) - p
    n = float(np.linalg.norm(step))
    if n == 0.0:
        return True
    d = run.direction(tip)
    return float(d @ step) > 0.0 and abs(float(d[0] * step[1] - d[1] * step[0])) <= COLLINEAR * n


def _hole_hit(region, p, q):
    """The first parameter along p->q at which the segment enters ``region`` (None: never), by sampling and
    bisection (to 1e-12 of the segment)."""
    n = 64
    s = np.linspace(0.0, 1.0, n + 1)
    pts = p[None, :] + s[:, None] * (q - p)[None, :]
    inside = np.asarray(region.contains(pts[:, 0], pts[:, 1], closed=True), dtype=bool)
    if not inside[1:].any():
        return None
    k = int(np.argmax(inside[1:])) + 1
    lo, hi = s[k - 1], s[k]
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        x = p + mid * (q - p)
        if bool(region.contains(x[0], x[1], closed=True)):
            hi = mid
        else:
            lo = mid
    return float(hi)


def plan_step(run: GrowthRun, scene: Scene) -> tuple[dict, dict]:
    """The moves of the next step {tip: (new end, status, note)} from each ok tip's ``last`` and the step's facts
    (the leading tip and its dK for the cycles, the critical load factor)."""
    g = scene.growth
    active = [i for i, t in enumerate(run.tips) if t.status == "ok"]
    info = {"critical_load_factor": None, "lead": None, "dK_lead": None, "da_lead": None}
    for i in active:
        t = run.tips[i]
        if t.last["K_eq"] <= 0.0:
            t.status, t.note = "closed", f"K_eq = {t.last['K_eq']:.4g} <= 0: the crack is closed here and does not grow"
    active = [i for i in active if run.tips[i].status == "ok"]
    if not active:
        return {}, info
    keq = {i: run.tips[i].last["K_eq"] for i in active}
    kmax = max(keq.values())
    if g.k_c is not None:
        info["critical_load_factor"] = g.k_c / kmax
        if kmax >= g.k_c:
            for i in active:
                run.tips[i].status = "k_c"
                run.tips[i].note = (f"K_eq = {keq[i]:.4g} at the load; k_c = {g.k_c:.4g} reached (critical load "
                                    f"factor {g.k_c / kmax:.4g}): the crack is unstable")
            return {}, info
    da = {i: g.increment for i in active}
    if g.paris is not None:
        lead = max(active, key=lambda i: keq[i])
        # factors equal to round-off (a symmetric pair of tips) advance alike: the symmetry is kept exactly
        ratio = {i: 1.0 if abs(keq[i] / kmax - 1.0) <= 1e-9 else keq[i] / kmax for i in active}
        da = {i: g.increment * ratio[i] ** g.paris.m for i in active}
        info.update(lead=lead, dK_lead=g.paris.delta * kmax)
    if g.final_length is not None:
        for k in {run.tips[i].crack for i in active}:
            mine = [i for i in active if run.tips[i].crack == k]
            rest = g.final_length - run.length(k, scene)
            grow = sum(da[i] for i in mine)
            if grow >= rest - 1e-12 * g.final_length:
                f = max(rest, 0.0) / grow
                for i in mine:
                    da[i] *= f
                    run.tips[i].status, run.tips[i].note = "final_length", f"the crack reached final_length = {g.final_length:g}"
                    # status set now; the move below still happens (the tip stops after it)
    moves = {}
    for i in active:
        t = run.tips[i]
        th = math.radians(t.last["kink_angle_deg"])
        e = np.asarray(t.last["direction"], dtype=float)
        d = np.array([e[0] * math.cos(th) - e[1] * math.sin(th), e[0] * math.sin(th) + e[1] * math.cos(th)])
        if da[i] <= 1e-12 * g.increment:
            continue
        moves[i] = (run.vertex(t) + da[i] * d, t.status, t.note)
    if info["lead"] is not None:
        info["da_lead"] = da[info["lead"]]
    for i in moves:                  # statuses other than ok come back from _advance
        if run.tips[i].status == "final_length":
            run.tips[i].status = "ok"
    return moves, info


def _paris_cycles(g, dk_before: float, dk_after: float | None, da: float) -> float:
    """Cycles of one step of the leading tip: trapezoid of da / (C dK^m) (explicit without a factor after)."""
    f0 = 1.0 / (g.paris.C * dk_before ** g.paris.m)
    if dk_after is None or dk_after <= 0.0:
        return da * f0
    return 0.5 * da * (f0 + 1.0 / (g.paris.C * dk_after ** g.paris.m))


def scene_hash(scene: Scene) -> str:
    """A digest of the scene (to refuse a --resume of another scene): its repr without object addresses, the
    number of steps and the final length left out."""
    import re

    if scene.growth is not None:        # a resumed run may go on for more steps or to another final length
        scene = replace(scene, growth=replace(scene.growth, steps=None, final_length=None))
    return hashlib.sha256(re.sub(r" at 0x[0-9a-f]+", "", repr(scene)).encode()).hexdigest()[:16]


def grow(scene: Scene, out: str, *, resume: bool = False, method: str | None = None, progress: bool | None = None,
         path_picture: str | None = None, say=None, reuse: bool = True, warm: bool = True,
         regrid: bool = True) -> GrowthRun:
    """Run the growth of ``scene`` (its ``[growth]`` table) into the folder ``out`` (module docstring); returns
    the final state.  ``reuse``/``warm``/``regrid``: reuse the pd-sa hierarchy / start from the previous solution /
    rebuild the grids near the new segments only (:mod:`pd_implicit.core.regrid`: the same grids) (all on; off to
    measure).  ``say(msg)`` for messages."""
    from .io import growth_output as gout
    from .pipeline import run as solve_scene

    say = say or (lambda msg: None)
    g = scene.growth
    if g is None:
        raise SceneError("growth", "missing section: pd-implicit grow needs a [growth] table")
    os.makedirs(out, exist_ok=True)
    state_path = os.path.join(out, "state.json")
    digest = scene_hash(scene)
    cache: dict | None = {} if reuse else None
    x0 = grids = None
    if resume and os.path.exists(state_path):
        with open(state_path) as fh:
            saved = json.load(fh)
        if saved.get("scene") != digest:
            raise InputError("--resume", f"{out} holds a run of another scene (or other growth settings)")
        run = GrowthRun.from_json(saved["run"])
        run.stopped = ""                 # the loop finds again whether (and why) the run is over
        say(f"resuming after step {run.step}")
        gout.truncate_csv(out, run.step)
    else:
        run = initial_run(scene)
        gout.start_csv(out)
        result = _solve(solve_scene, replace(scene, cracks=run.segments()), method, None, cache)
        _tip_params(result, run, scene)
        run.history.append(_step_facts(result, 0, cache, set()))
        x0 = result.u
        grids = _grids(result) if regrid else None
        method = _resolved(result, method, scene)
        gout.write_step(out, 0, result, run, scene, {})
        _save(state_path, run, digest)
    total = g.steps if g.steps is not None else None
    bar = _bar(progress, total, run.step)
    try:
        while not run.stopped:
            if g.steps is not None and run.step >= g.steps:
                run.stopped = f"{g.steps} steps done"
                break
            n = run.step + 1
            before = {i: (dict(t.last) if t.last else None) for i, t in enumerate(run.tips)}
            was_ok = [i for i, t in enumerate(run.tips) if t.status == "ok"]
            moves, info = plan_step(run, scene)
            if not moves:               # nothing moves: no step n (the statuses are in growth.json)
                run.stopped = _why_stopped(run)
                break
            prev_segments = run.segments()
            _advance(run, scene, moves)
            prev_scene = replace(scene, cracks=prev_segments)
            trial = replace(scene, cracks=run.segments())
            had = set(cache) if cache is not None else set()
            try:
                result = _solve(solve_scene, trial, method, x0 if warm else None, cache,
                                held=needs_held_check(prev_scene, trial), previous=grids)
            except SceneError as exc:
                if exc.field not in ("crack", "support") and not exc.field.startswith("hole"):
                    raise
                for i in moves:
                    t = run.tips[i]
                    t.note = (f"{t.note}; " if t.status != "ok" and t.note else "") + f"not solved: {exc.message}"
                    t.status = "separated"
                run.stopped = f"step {n} not solved: the crack leaves a piece unheld ({exc.message})"
                run.step = n
                gout.append_rows(out, n, run, scene, was_ok, before, run.cycles)
                _save(state_path, run, digest)
                break
            x0 = result.u
            grids = _grids(result) if regrid else None
            _tip_params(result, run, scene)
            if g.paris is not None and info["lead"] is not None:
                lead = run.tips[info["lead"]]
                after = g.paris.delta * lead.last["K_eq"] if (lead.status == "ok" and lead.last) else None
                run.cycles += _paris_cycles(g, info["dK_lead"], after, info["da_lead"])
            run.step = n
            facts = _step_facts(result, n, cache, had)
            facts.update({k: v for k, v in info.items() if k in ("critical_load_factor", "lead", "dK_lead", "da_lead")})
            run.history.append(facts)
            gout.append_rows(out, n, run, scene, was_ok, before, run.cycles)
            gout.write_step(out, n, result, run, scene, facts)
            _save(state_path, run, digest)
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(f"{facts['symmetry']}, {facts['solve_s']:.2f} s")
            else:
                say(f"step {n}: solved ({facts['symmetry']}; {facts['method']}, {facts['iterations']} iterations, "
                    f"{facts['solve_s']:.2f} s)")
            if not result.converged:
                run.stopped = f"step {n}: the solver did not reach rtol"
                break
            if cache is not None and facts.get("rebuild"):
                cache.clear()
            if all(t.status != "ok" for t in run.tips):
                run.stopped = _why_stopped(run)
    finally:                             # whatever stopped the run, what was solved is on disk
        if bar is not None:
            bar.close()
        _save(state_path, run, digest)
        gout.write_growth_json(out, run, scene)
    if path_picture:
        gout.path_picture(out, run, path_picture)
    return run


def _resolved(result, method, scene):
    """The method step 0 used when ``auto`` chose one for every block (the later steps skip the choice, which counts
    K's nonzeros); else ``method`` as given."""
    if (method or scene.solver.method) != "auto":
        return method
    used = {s.result.method for s in result.blocks.values()}
    return used.pop() if len(used) == 1 and used <= {"amg", "direct"} else method


def needs_held_check(before: Scene, after: Scene) -> bool:
    """Can the segments ``after`` has and ``before`` had not change which pieces the plate falls into?  Not when every
    new segment stays more than a horizon and a spacing away from the plate's outline, every hole's rim and every
    segment it does not share an end with: a cut that ends inside the material, away from every other cut, leaves
    the material around its free end connected, so the pieces (and what holds them, already checked for ``before``)
    are those of ``before``.  True (check) otherwise."""
    from .geometry import segment_distance

    old = {(c.start, c.end) for c in before.cracks}
    new = [c for c in after.cracks if (c.start, c.end) not in old]
    if not new:
        return False
    d = before.discretization
    gap = (d.horizon + 1.0) * d.spacing
    hw, hl = after.plate.width / 2, after.plate.length / 2
    for c in new:
        a, b = np.asarray(c.start, dtype=float), np.asarray(c.end, dtype=float)
        for p in (a, b):          # the segment lies in the plate (convex): its distance to the outline is an end's
            if min(hw - abs(p[0]), hl - abs(p[1])) <= gap:
                return True
        n = max(int(math.ceil(2.0 * np.linalg.norm(b - a) / d.spacing)), 1)
        pts = a[None, :] + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)[None, :]
        for hole in after.holes:
            if float(np.min(hole.region.distance_to_outline(pts[:, 0], pts[:, 1]))) <= gap + 0.5 * d.spacing:
                return True
        for o in after.cracks:
            if o is c or {o.start, o.end} & {c.start, c.end}:
                continue
            oa, ob = np.asarray(o.start, dtype=float), np.asarray(o.end, dtype=float)
            dist = min(float(np.min(segment_distance(pts[:, 0], pts[:, 1], oa, ob))),
                       float(np.min(segment_distance(np.array([oa[0], ob[0]]), np.array([oa[1], ob[1]]), a, b))))
            if dist <= gap + 0.5 * d.spacing:
                return True
    return False


def _why_stopped(run: GrowthRun) -> str:
    return "every tip stopped: " + "; ".join(f"tip {i} {t.status}" + (f" ({t.note})" if t.note else "")
                                             for i, t in enumerate(run.tips))


def _grids(result) -> tuple:
    """``previous`` for the next step's discretize: the whole grid only where it was solved (a reduced run's whole
    grid is never built, issue 30), the solved grid, and the loads (the symmetry check compares them)."""
    return (None if result.symmetry else result.grid), result.solve_grid, result.scene.loads


def _solve(solve_scene, scene, method, x0, cache, held: bool = True, previous=None):
    return solve_scene(scene, method=method, x0=x0, amg_cache=cache, held=held, previous=previous)


def _step_facts(result, n: int, cache, had: set) -> dict:
    """What a step's SUMMARY.json and growth.json record about its solve: symmetry used, method, iterations, times,
    whether the reused hierarchy is to be rebuilt."""
    from .core import symmetry as sym

    its = {b: s.result.iterations for b, s in result.blocks.items()}
    methods = {b: s.result.method for b, s in result.blocks.items()}
    facts = {"step": n, "symmetry": sym.describe(result.symmetry), "method": ",".join(sorted(set(methods.values()))),
             "iterations": int(max(its.values()) if its else 0), "iterations_per_block": its,
             "solve_s": float(result.timings.get("solve", 0.0)), "assemble_s": float(result.timings.get("assemble", 0.0)),
             "total_s": float(result.timings.get("total", 0.0)), "converged": bool(result.converged),
             "warm_start": any("warm start" in note for s in result.blocks.values() for note in s.result.notes)}
    if cache is not None:
        built = cache.setdefault("_built_iterations", {})
        rebuild = False
        for b, it in its.items():
            key = f"{b}:{result.blocks[b].system.n}"
            if methods[b] != "amg":
                continue
            if key not in built:
                built[key] = it
            elif it > REBUILD_FACTOR * max(built[key], 1):
                rebuild = True
        from .linalg.amg import hierarchy_key

        facts["hierarchy_reused"] = any(hierarchy_key(s.system.n, s.system.blocksize) in had
                                        for s in result.blocks.values())
        facts["rebuild"] = rebuild
        if rebuild:
            cache.pop("_built_iterations", None)
    return facts


def _save(path: str, run: GrowthRun, digest: str) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump({"scene": digest, "run": run.to_json()}, fh, indent=1)
    os.replace(tmp, path)


def _bar(progress, total, done):
    """A tqdm bar over the steps on a terminal (``progress`` None: when stderr is one)."""
    if progress is False or (progress is None and not sys.stderr.isatty()):
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(total=total, initial=done, desc="growth", unit="step", file=sys.stderr)
