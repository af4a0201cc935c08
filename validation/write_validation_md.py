"""Write docs/validation.md from the full-run CSVs of ``pd-implicit validate`` (validation/results/<case>.csv).

    python3 validation/write_validation_md.py

The figures docs/figures/validate_<case>.png are redrawn from the same CSVs.  Every number in the tables
is read from those CSVs (PD values, references with their sources, errors,
runtimes); the prose around them is below.  A case whose CSV is missing is reported as not run.
"""
from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from pd_implicit.verification import suite  # noqa: E402

RESULTS = os.path.join(HERE, "results")
DOC = os.path.join(ROOT, "docs", "validation.md")

HEAD = """# Validation (`pd-implicit validate`)

`pd-implicit validate [CASE ...] [--quick] [--out DIR] [--spacing DX] [--list]` runs the seed's section-4
examples, in-plane cracks in tension (mode I and mixed), thin plates against Navier's series and the model's
own energy release rate, a hole in tension (Kirsch) and a point force (`--list` names them all), prints one
line per solve as it finishes, writes
`DIR/<case>.csv` (one row per solve: PD value, reference and its source, relative error, spacing, DOFs,
time) and `DIR/validate_<case>.png` (DIR: `--out`, default `./pd-implicit-validate`), and checks stated
bands and trends (exit 0: all passed, 1: a check failed, 2: bad input). It runs from an installed package
(the suite and its reference CSVs are package data). `--quick` (CI, `tests/verification/test_suite.py`) uses coarse
spacings and two or three points per case, writes `<case>_quick.csv`, and runs in about 30 s in total (2026-12-16, 18 cases).
The case registry is `pd_implicit/verification/suite.py`; the scenes come from builders in `pd_implicit/gallery.py`
(`central_crack`, `edge_crack_bending`, `double_edge_crack_bending`, `inclined_crack_bending`,
`tension_crack`). This page is written by `python3 validation/write_validation_md.py` from the CSVs of a
full run into `validation/results` (`pd-implicit validate --out validation/results`), which also redraws
`docs/figures/validate_<case>.png`.

**Reference policy.** Published numbers are used only where we hold them with their source:
Sosa & Eischen 1986 via the seed's Table 1 (`pd_implicit/verification/references/table1_sosa_eischen.csv`, W/2h = 2,
2a/W = 0.1 ... 0.7) and closed-form handbook formulas for the in-plane cracks
(`pd_implicit/verification/references/inplane_tada.csv`). The reference curves of the seed's Figs. 8, 10, 12, 14 and 15
(Sosa & Eischen [12] at W/2h = 6, 10; DBEM [15]; RKPM [21]; Sih [35]; Joseph & Erdogan [36]; Refs. [17],
[35] for J) are only plotted in the paper, and we have no tabulated values: for those cases
**no published numbers are at hand: trend only** -- the suite checks the trend the paper describes and
nothing here is digitised from a figure.

**Fracture post-processing.** The fracture module's defaults (docs/fracture.md), the seed's domains
r_in = 4 dx, r_out = 6 ... 10 dx; a case's value is the mean over the domains that stay inside the plate and
clear of the other crack end (`domains_valid`) and over the tips (symmetric cases). Section 4.4 adds the
smaller domains 2-4 and 3-5 dx so that the coarse quick spacing keeps a valid domain (at dx = 0.04 the paper's
domains are all valid). Normalisation: F1 = K1 / (M sqrt(a)) under edge moment M, F1 = K1 / (p0 (W/2)^2
sqrt(a)) under pressure, K_I / (s sqrt(pi a)) in tension.
"""

SECTIONS = [
    ("4.1 Flat square shell with a central crack under uniform pressure", ["4.1-conv", "4.1"], """
W = L = 2 mm, E = 1000 GPa, nu = 0.3, p0 = 1 MPa, simply supported top and bottom (the seed's Fig. 6).
Fig. 7 style: the error of K1 against Sosa & Eischen with the spacing (2a/W = 0.3 and 0.5); Fig. 8 style:
F1 against 2a/W for W/2h = 2, 6, 10. Only W/2h = 2 and 2a/W <= 0.7 have reference numbers (Table 1);
for W/2h = 6, 10 and 2a/W = 0.8, 0.9 the check is the paper's trend (F1 rises for long cracks, as in
Fig. 8 and Fig. 10). The domain-by-domain Table 1 study (eight post-processing variants, five spacings
down to 0.003125 mm) is `validation/table1.py` -> `validation/results/table1.md` and
`docs/figures/convergence_K1.png`; the suite does not duplicate it.
"""),
    ("4.2 Flat rectangular shell with an edge crack under bending load", ["4.2"], """
L = 2, W = 1 mm, E = 210 GPa, nu = 0.3, M = 1 N mm/mm on top and bottom, simply supported top and bottom,
W/h = 2 and 10, a/W = 0.1 ... 0.9, dx = 0.008 mm (the paper's). The crack runs from outside the left edge
to x = -W/2 + a. **No published numbers at hand: trend only** (DBEM [15] and RKPM [21] are only plotted
in Fig. 10). The paper: F1 about constant for a/W < 0.6, rising sharply beyond. Checks: spread of F1 over
a/W <= 0.5 at most 15 %; every F1 at a/W >= 0.8 above every F1 at a/W <= 0.5.
"""),
    ("4.3 Flat square shell with symmetric double edge cracks under bending load", ["4.3"], """
The 4.1 plate and material, M = 1 on top and bottom, simply supported top and bottom, W/2h = 2 and 10,
2c/W = 0.1 ... 0.9, dx = 0.008 mm. We read 2c as the distance between the two tips (the paper: "F1 greatly
increases with smaller c ... when the distance between crack tips becomes closer"), so each edge crack is
a = W/2 - c long and F1 = K1 / (M sqrt(a)); this reading is ours. **No published numbers at hand: trend
only** (Sosa & Eischen [12] and DBEM [15] are only plotted in Fig. 12). Checks: F1 strictly falls as
2c/W grows over 2c/W <= 0.5, and F1 at the smallest c is at least 1.3 times the series minimum
("greatly"). A first version of the check demanded the fall over the whole range 2c/W = 0.1 ... 0.9 and
**failed** on the full run: F1 has a minimum near 2c/W = 0.7 and rises again at 0.8 and 0.9, where each
edge crack is short (a = 0.2, 0.1 mm) and F1 = K1 / (M sqrt(a)) tends to its short-edge-crack value, the
same rise seen in 4.2 at a/W = 0.1. Whether the paper's Fig. 12 shows this minimum we cannot say without
its numbers; the paper's sentence is about small c, so the check was narrowed to 2c/W <= 0.5.
"""),
    ("4.4 Flat square shell with an inclined center crack under bending load", ["4.4-F1", "4.4-conv", "4.4-J", "4.4-modes", "plate-modes-fe"], """
L = W = 10 mm, 2a = 1 mm, E = 200 GPa, M = 1 on top and bottom, simply supported top and bottom (free sides),
dx = 0.04 mm. Fig. 14 style (4.4-F1): F1 = K1 / (M sqrt(a)) against h/a = 0.05 ... 10 at phi = 0, nu = 0.3 (and
nu = 0 at the referenced h/a), the scene's default domains. **Reference: computed, not published** -- the
seed's "Sih [35]" curve is the infinite Reissner plate (`reissner_through_crack_bending.csv`, computed for this
project, plotted dashed), and the 10 x 10 plate with its supports is *not* close to infinite at nu = 0.3: an
independent Mindlin FE of the same plate (`validation/mindlin_fe.py`, MITC4; `reissner_finite_plate_fe.csv`,
computed) puts it -1.6 % below the infinite plate at nu = 0.3 and +0.75 % above at nu = 0 (h/a = 1), because
the supports stop the anticlastic curvature (M_yy = 0.977 M at the crack, nu = 0.3) and the crack interacts
with the free edges. The suite compares with the FE of the same plate (h/a = 0.1, 0.5, 1, 2, 4) and checks
that the PD lies on the FE's side of the infinite plate; the evidence is in docs/fracture.md ("Section 4.4:
the finite plate, not the model"). This explains the "2 % gap that refinement does not close" of issue 19:
the PD converges to the finite plate (h/a = 1: +1.5 / +0.5 / +0.1 % at dx = 0.04 / 0.02 / 0.01), and the near
agreement with the infinite plate at dx = 0.04 was the discretization error cancelling the finite-plate
effect. 4.4-conv: the convergence rows (dx = 0.08, 0.04, 0.02 at h/a = 0.5 and 1, both nu) against the FE.
Fig. 15 style (4.4-J): J (plate + membrane, per unit crack-front length) against the crack angle
phi = 0 ... 90 degrees at h/a = 2 for nu = 0 and 0.3; **no published numbers at hand: trend only**. Checks:
J falls from phi = 0 to 90 degrees and does not rise by more than 5 % between neighbouring angles. One exact
value: with nu = 0 the uncracked field (M_yy only) already leaves a crack along y (phi = 90 degrees)
traction-free, so J(90) = 0; the check allows 1 % of J(0). 4.4-J keeps the small domains 2-4 and 3-5 dx
beside the default ones (its table predates issue 19; at dx = 0.04 all are valid). 4.4-modes: the separated
plate factors K1, K2, K3 / (M sqrt(a)) against the angle (h/a = 2, nu = 0.3) by interaction integrals
(docs/fracture.md, "Mixed mode": the integrals carry their equilibrium terms, so they do not depend on the
domain; the plate factors are then scaled to the EDI's J); **no published numbers for this finite plate: trend
only** -- pure mode 1 at phi = 0, K1 falling with the angle, a twisting mode at 45 degrees. The series plate_scale
is that scale for the worst valid domain, sqrt(J_plate / Eq. (41) of the raw factors): 0.991-1.007 at 0-90 degrees
here with both bending modes' fields centred on the plate field's own tips and the uniform moment along the crack
fitted and removed before the integrals (both the default since 2026-12-17; before the removal 0.994-1.008 at 0-75
degrees and 1.022 at 90, where the EDI varied by 10 % over the domains: the crack runs along the bending stress, and
the removal takes that residue out, docs/fracture.md "The uniform field along the crack"); the raw integrals' own
distance from the seed's Eq. (41), which falls with the spacing (docs/fracture.md); Eq. (41) with the EDI's J is
therefore not a check of the plate factors. With nu = 0 the EDI's J at 90 degrees (exactly 0 in the continuum) is
now -1.5e-4 of J(0) (+4e-3 before the removal).
K3 is small and negative at every angle; its share of J is below 1 %, and it is not reliable at this spacing: against the infinite plate's computed
factors (`reissner_twist_fe.csv`, independent FE; `validation/plate_modes_fe.py` on a plate 40 a wide with nu = 0) K3
is 6-34 % off at dx = 0.04 and 0.02, while K1 and K2 are within 0.5 % at 45 degrees (docs/fracture.md, "Against
independent finite elements"). At 45 degrees the crack runs through grid points; since the side rule of 2026-12-17
for points on an inclined crack's line both tips see the same discrete crack and the half-turn reduction applies.
plate-modes-fe (added 2026-12-17): the same crack (h/a = 2) in a plate 40 a wide with nu = 0 (the supports then
cause no anticlastic moment), crack angles 15, 45, 75 degrees, against the infinite plate's factors superposed from
two **computed** references (not published): F1 of `reissner_through_crack_bending.csv` and F2, F3 of
`reissner_twist_fe.csv` (independent MITC4 FE under remote twist, with interaction integrals that reproduce the F1
table to 1.2e-4). Checked where K1 is the larger factor or of the size of K2: K1 within 1 %, K2 within 5 %; measured
K1 +0.8 / -0.4 %, K2 +2.7 / +0.5 % at 15 / 45 degrees with the uniform field along the crack removed (+0.5 / -0.4 %
and +4.2 / +0.5 % before it; at 15 degrees K2, a fifth of K1, takes about 1 % of K1 from the other mode; at 45 degrees
and dx = 0.02 K1 -0.3 %, K2 +0.4 %, `validation/plate_modes_fe.py`). Not checked: 75 degrees, where the small K1
(+1.9 %, +6.8 % before the removal) takes about 1 % of K2 from the other mode, and K3, which is 6-34 % off at this
spacing. The plate's own size is not removed (a few tenths of a per cent).
"""),
    ("Thin plates (issue 16): spacing larger than the thickness", ["thin-navier", "thin-navier-patch", "thin-crack",
                                                                    "thin-crack-G"], """
The capped transverse-shear stiffness `k_s G h min(1, h^2 / dx^2)` (docs/model.md) against three references.
**thin-navier**, **thin-navier-patch**: the simply supported square (all four edges, W = 1, E = 1, nu = 0.3,
p = 1) under uniform pressure and under a central W/5 x W/5 patch, the centre deflection as w D / (p W^4)
against Navier's double series with the Mindlin shear term (`pd_implicit/verification/closed_form.py`;
Timoshenko & Woinowsky-Krieger secs. 28 and 30, Wang, Reddy & Lee ch. 6; the series are checked in the tests
against Timoshenko's tabulated 0.00406, 0.0479 and 0.01160), W/h = 10 ... 10,000 on 41 and 101 points a side:
h/dx from 10.1 down to 0.0041. Within 0.32 % (uniform) and 0.60 % (patch) everywhere, and within 0.25 % / 0.20 %
at the issue's two targets (W/h = 100 at h/dx = 0.41, W/h = 1000 at h/dx = 0.041; before the cap 0.987 and
0.487). **thin-crack**: the seed's 4.1 plate (2a/W = 0.3) at W/2h = 20, 100, 200, 400 on coarse grids (h/dx = 1
... 0.05, at least 40 points a side so that a = 6 dx) against the same plate on a 1000 x 1000 grid (h/dx = 25,
5, 2.5, 1.25: the shear term uncapped), K1 from that grid's own energy release rate (its EDI is biased for slender
plates, docs/fracture.md "Slender plates"), computed by `validation/thin_crack_reference.py`
(`pd_implicit/verification/references/thin_crack_fine.csv`). What the differences are: below h = dx the model is
the plate of thickness dx (K1 the same to every digit at every W/2h on one grid: the case's first check), so
a coarse grid gives the K1 of a thicker plate -- F1 = 0.3394 at W/2h = 20 against 0.3226 at 400 on the fine
grid, 5 % apart -- plus the coarse grid's own error (+2.5 % at 40 points, W/2h = 20, where nothing is capped).
The issue's check (W/2h = 200: K1 at h/dx = 0.2 within 3 % of h/dx = 0.8) holds: +0.21 %. **thin-crack-G**: on the
same coarse grids, the EDI's K1 against the K1 of the model's own energy release rate (two solves, both tips one
spacing on), with the paper's domain 4-10 and with the slender-plate rule's domain
(`edi_rule_domain`: r_in = max(4, 0.25 a / max(h, dx)) dx, r_out = 2.5 r_in). With 4-10 the EDI is up to +4.2 %
high (W/2h = 400, h/dx = 0.5, 400 points: the issue's 2 % is **missed** there with the paper's domain, and +3.2 % at
W/2h = 200, h/dx = 0.8); with the rule's domain it is within 0.58 % on every grid (+0.54 % at W/2h = 200,
h/dx = 0.8). The result of a solve says so in a note when its domains are too small for the plate's slenderness.
"""),
    ("Holes, free edges and local loads (issues 15, 28)", ["kirsch", "kirsch-rim", "navier-point", "bowie",
                                                            "bending-hole", "bending-hole-rim", "free-edge"], """
**kirsch**: a circular hole of radius R = 1 in a free 40 R x 40 R plate (h = 0.1, E = 1000, nu = 0.3) pulled by a
uniform stress s = 1 on its top and bottom edges; the hole's change of diameter along the load and across it,
read at the plate points nearest the rim on the axes, against Kirsch's infinite-plate displacements at those
points (plane stress; `_kirsch_u`, checked in the tests against the strains of Kirsch's stresses and the rim
values u_r = (sR/E)(1 + 2 cos 2t), u_t = -(2sR/E) sin 2t). R/dx = 5, 10, 20. The plate size matters for
displacements (Kirsch's perturbation decays like R^2/r): at W = 20 R the diameter across the load stays 5 % off at
every spacing, at 40 R it is within 0.5 %. `python3 validation/kirsch.py` (2026-12-16; errors against Kirsch at the
PD points; u errors as the largest over the points within 0.75 dx of the rim, relative to 3 s R / E):

| W/R | R/dx | DOFs | diameter along the load | across | max u_r err | max u_theta err | sigma_yy at the rim point on the x axis | Kirsch there | err |
|---|---|---|---|---|---|---|---|---|---|
| 20 | 5 | 19,840 | +7.55% | +5.12% | 7.42% | 7.58% | 2.3443 at (1.1, -0.1) | 2.3852 | -1.72% |
| 20 | 10 | 79,368 | +4.70% | +4.76% | 4.84% | 5.86% | 2.6045 at (1.05, -0.05) | 2.6690 | -2.41% |
| 20 | 20 | 317,472 | +3.68% | +5.37% | 3.85% | 4.34% | 2.7124 at (1.025, -0.025) | 2.8293 | -4.13% |
| 40 | 5 | 79,840 | +5.07% | -0.24% | 4.97% | 5.62% | 2.2932 at (1.1, -0.1) | 2.3852 | -3.86% |
| 40 | 10 | 319,368 | +2.37% | -0.50% | 2.57% | 4.33% | 2.5489 at (1.05, -0.05) | 2.6690 | -4.50% |
| 40 | 20 | 1,277,472 | +1.43% | +0.15% | 1.63% | 2.38% | 2.6550 at (1.025, -0.025) | 2.8293 | -6.16% |

The rim's displacements converge (u_r within 3 % from R/dx = 10 at W = 40 R: issue 15's target), first order.
The **stress concentration does not**: the recovered membrane stress (N_yy / h from the nonlocal gradient,
docs/fracture.md) at the rim point is 4-6 % below Kirsch at that point and the gap grows as the point comes
closer to the rim (r = 1.1 R ... 1.025 R): the nonlocal gradient of a point dx/2 from a free surface averages
over a one-sided family across the steep rise of the stress (Kirsch's hoop stress falls from 3 s to 2.4 s within
0.1 R). The hoop stress concentration (3 in an infinite plate; Heywood's finite-width factor is not needed at
W = 40 R) is therefore **not** validated to a few per cent by this stress recovery (the table above was measured
with Eq. 33's gradient, before issue 28).

**kirsch-rim** (issue 28): the same solves; the stress concentration on the rim itself (SUMMARY.json `holes`,
`pd_implicit/post/rim.py`: each near-rim point's quadratic fit carries the displacement to the rim, the hoop strain
is its derivative along the rim, `N_tt = E h eps_tt` on the traction-free rim). On Kirsch's *exact* displacements
this recovery gives 2.966 / 2.994 at R/dx = 10 / 20 (rms error over the rim 0.018 / 0.0046 s, order 2;
`tests/post/test_rim.py`); on the PD solution the concentration is 5-7 % high and not converging: the model's
free-surface layer at a curved rim (docs/boundaries.md), which the free-edge profile of issue 28 does not reach.
**navier-point**: the simply supported square under a central point force P (spread over the four points around
it, docs/model.md), w a quarter span away, (W/4, 0), against the local-load Navier series with the Mindlin term
(singular at the force itself), W/h = 10, 100, 1000 on 21, 41, 81 points: first-order-plus convergence
(-0.95 / -0.29 / -0.11 % at W/h = 100).

**bowie**: Bowie's problem, radial cracks of length s from the rim of a circular hole (R = 1) across the load, in
a free square plate W = 20 R pulled by s = 1 on its top and bottom edges; two symmetric cracks (quarter plate) for
s/R = 0.1 ... 2 and one crack (half plate) at s/R = 0.5, 1, 2. K_I from the model's own energy release rate (two
solves, s - dx and s + dx: a central difference at s; K_I = sqrt(E G / h)), so the EDI's domains, which would cross
the hole for short cracks, are not involved. R/dx = 40 for s/R < 0.5 (s >= 4 spacings), 20 beyond. The
reference is **computed**: an independent plane-stress FE of the same finite plate (`validation/bowie_fe.py`: 6-node
triangles on a graded mesh, quarter-point tip elements, J by three domain integrals that agree to 2e-6, mesh
changes below 2e-5; checked against Kirsch's 3 (3.0000 extrapolated from W = 20, 40, 80 R), Feddersen's centre crack
(+0.02 %) and the small-crack limit 1.1215 x 3). Published Bowie tables were not at hand; the FE extrapolated to the
infinite plate lies within -0.9 ... +2.2 % of the two-crack fit F = 0.5 (3 - l)(1 + 1.243 (1 - l)^3), l = s/(R + s),
commonly attributed to Tada, Paris & Irwin (found only in unattributed scripts). The finite square plate raises F by
3 ... 15 % over the infinite one (the most at s/R = 2), which is why the comparison is with the same plate.
Convergence of the PD (two cracks, measured 2026-12-16 with the same script):

| s/R | R/dx = 10 | 20 | 40 |
|---|---|---|---|
| 0.1 | - | +3.10 % | +2.66 % |
| 0.2 | - | +1.75 % | +1.02 % |
| 0.5 | +1.67 % | +0.73 % | - |
| 1.0 | +1.20 % | +0.60 % | - |

The error falls about first order where s spans many spacings (s/R >= 0.5) and slowly where the crack is only 4-8
spacings long (s/R = 0.1, 0.2): there the crack is as short as the horizon (3 spacings).

**bending-hole**: the same free W = 20 R plate with the hole, bent by M = 1 on its top and bottom edges, R/h = 2
and 10, R/dx = 10, 20, 40: M_yy at x = 1.25 R on the row of points next to the x axis (y = -dx/2; linear between
the two points around it), a quarter radius from the rim where M_yy is 1.5-1.6 M, measured +3.02 / +0.63 / +0.39 %
(R/h = 2) and +2.11 / +0.75 / +0.43 % (R/h = 10), against M_yy(1.25 R, 0) of an independent Mindlin FE of the same
plate (**computed**, `validation/bending_hole_fe.py`: MITC4 in its covariant form on a polar-graded mesh, changes
below 0.01 % between the two finest meshes; its rim concentration tends to Kirchhoff's (5 + 3 nu)/(3 + nu) = 1.788
as R/h grows and to Kirsch's 3 as R/h falls, and an exact infinite-plate Reissner-Mindlin solution in the script
agrees with its W -> infinity extrapolation to 1e-5). The FE's rim concentrations (the issue's bending SCF) at
W = 20 R: 2.291, 2.081, 1.952, 1.865, 1.835, 1.820, 1.811 at R/h = 0.5, 1, 2, 5, 10, 20, 50
(`verification/references/bending_hole_fe.csv`; the infinite plate 0.9-1.4 % lower; the only published numbers
found, a curve fit to Roark's chart, are 0.1-2.1 % below the infinite plate). **The PD does not validate the
concentration itself**: as for Kirsch's hoop stress, the PD resultants at the point dx/2 from the rim are 4 % low
(R/h = 10, R/dx = 20), and a rim recovery from the displacements of the first rows (a Fourier fit in the angle,
tried on Kirsch's plate) gave 3.2-3.7 instead of 3, not converging: the rim rows of the PD are too compliant
(Kirsch's diameter change along the load is +1.4 % at R/dx = 20). A quarter radius from the rim the PD field converges to the
FE (the numbers above; +0.2 % one radius from the rim at R/dx = 10).

**bending-hole-rim** (issue 28): the same solves; M_tt on the rim itself over M (`holes`, as kirsch-rim) against
the FE's rim concentration. It does **not** converge: within 1-4 % at R/dx = 10 and 20, worse at 40 (the rows
show it): as dx falls the rim value follows the first rows ever more closely, and those carry the model's
free-surface layer (docs/boundaries.md).

**free-edge** (issue 28): a free strip 1 x 4 (h = 0.1, E = 1000, nu = 0.3) pulled (bent) uniformly on its short
edges has the uniform stress (moment) along its free long sides: the value at the first point of the middle row,
dx/2 from the free side, against 1 (closed form). Before issue 28 it was 0.920 / 0.919 / 0.919 pulled and
0.931 / 0.922 / 0.920 bent at W/dx = 20 / 40 / 80, the layer not shrinking; with the free-edge profile
(`pd_implicit/core/free_edge.py`, docs/model.md) the strip is exact from W/dx = 40 (at W/dx = 20 the strip is too
narrow for the profile and keeps the moments scheme).
"""),
    ("In-plane cracks in tension: mode I (centre, edge) and mixed mode (inclined)", ["tension-centre", "tension-edge", "tension-inclined", "tension-inclined-energy"], """
tension-inclined: a centre crack 2a = 0.5 at b = 15 ... 75 degrees in a free 6 x 6 plate (24 a) pulled along
y, K_I and K_II by the membrane interaction integrals (docs/fracture.md, "Mixed mode"), against the
infinite-plate closed form K_I = s sqrt(pi a) cos^2 b, K_II = s sqrt(pi a) sin b cos b (the load resolved on
the crack; Tada, Paris & Irwin); a = 40 spacings (the unit tests check a = 20 spacings against the same 3 %).
tension-inclined-energy: the same solves, the energy identity J_membrane = h (K_I^2 + K_II^2) / E of the
interaction integrals' factors against the EDI's J, domain by domain (the value is the worst valid domain of
either tip), against issue 14's 1 %. At a = 20 spacings it is 1.5 / 2.2 % low at 60 / 75 degrees; the gap is the
EDI's discretization error and closes with the spacing (docs/fracture.md). On the mode-I scenes below it is not
a suite check; measured at their spacing 0.0125 (domains 4-6 ... 4-10): centre crack 2a/W = 0.1 / 0.3 / 0.5 / 0.7
(a = 8 / 24 / 40 / 56 spacings) 0.968-0.972 / 0.989-0.996 / 0.994-1.001 / 0.996-1.003; edge crack a/W = 0.1 /
0.3 / 0.6: 0.992-0.999 / 1.001-1.008 / 1.009-1.017 -- **outside 1 % for the shortest centre crack (8 spacings)
and the deepest edge crack**.

A free plate W = 2, L = 4 (L/W = 2), h = 0.1, E = 1e6, nu = 0.3, pulled by a uniform stress s = 1 on its
top and bottom edges (self-equilibrated; the rigid modes are removed), K_I from the membrane interaction
integral (plane stress; pure mode I). References (closed form, Tada, Paris & Irwin, *The Stress
Analysis of Cracks Handbook*): centre crack, Feddersen's secant correction
K_I = s sqrt(pi a) sqrt(sec(pi a / W)), 2a/W = 0.1 ... 0.7; edge crack,
K_I = s sqrt(pi a) (1.12 - 0.231 r + 10.55 r^2 - 21.72 r^3 + 30.39 r^4), r = a/W <= 0.6 (the formula's
range). Assumptions and deviations: the secant formula is for an infinitely long strip; our L/W = 2 plate is
finite, which raises K_I slightly for the longest cracks. The edge-crack polynomial is for uniform end
stress with the ends free to rotate and a long enough specimen (half-length at least W); our free plate
has half-length = W, uniform end stress and no end constraint, so it matches. We do not quote the
handbook's accuracy statements (not at hand); the edge-crack formula is only used for a/W <= 0.6.
"""),
    ("Crack growth (issue 29)", ["growth-inclined", "growth-paris", "growth-bowie", "growth-bending"], """
Each case is one growth run (`pd_implicit.growth.grow`, the scene's `[growth]` table, maximum hoop stress
criterion) whose rows share it: a row's s is the whole run's, its `converged` that every step converged. The
settings, the method and the step-by-step figures are in docs/growth.md; the cases
(`pd_implicit/verification/growth_cases.py`) check issue 29's "Done when". growth-inclined: the 45-degree centre
crack in tension (free plate 10 a wide, a = 24 spacings, grown by a per tip in steps of a/5, domains inside one
increment): the first kink against Erdogan & Sih's -53.13 degrees for K_II / K_I = 1 (within 2), the newest
segments against perpendicular to the load (within 5), the two paths as each other's half-turn image (within one
spacing). growth-paris: a centre crack (W = 20 a0, a0 = 10 spacings) grown from a0 to 4 a0 under
da/dN = C dK^m (m = 3), its cycles against the quadrature of da / (C dK^m) with Feddersen's finite-width K
(within 3 %) at increments a0/4 and a0/8 (the halving changes them by less than 1 %). growth-bowie: one crack
from a hole's rim grows straight across the load (within one spacing; the tip where straight growth puts it).
growth-bending: the section 4.4 plate with its 45-degree crack under edge moments grows (no reference path: every
step solved with both tips growing, the half-turn image, K1 rising); its path picture is
docs/figures/growth_bending.png. Quick mode (CI, seconds per case): a = 12 spacings, a0 = 5 spacings, coarser
Bowie and bending grids with fewer steps, the bands stated in each check.
"""),
]


RUNS = """
## What was run (full resolution), and how long it took

On this 2-core, 24 GB machine, 2026-12-16, one process (`pd-implicit validate --out validation/results`, the
cases one after the other; wall time per case, solves plus post-processing):

| case | spacing (mm) | solves | wall time of the case |
|---|---|---|---|
| 4.1-conv | 0.05 ... 0.00625 | 8 | 18 s |
| 4.1 | 0.00625 (the paper's) | 27 | 132 s (76,800 DOFs each, quarter plate) |
| 4.2 | 0.008 (the paper's) | 18 | 51 s |
| 4.3 | 0.008 (the paper's) | 18 | 54 s |
| 4.4-F1 | 0.04 (the paper's) | 25 | 62 s |
| 4.4-conv | 0.08, 0.04, 0.02 | 12 | 57 s |
| 4.4-J | 0.04 (the paper's) | 14 | 96 s (the inclined cracks have no mirror symmetry: 187,500 DOFs each when run; since the half-turn reduction 93,750) |
| 4.4-modes | 0.04 | 7 (4 series each) | 49 s of solves (93,750 DOFs by the half-turn, at 45 degrees too since 2026-12-17; 46,875 at 0 and 90, mirror planes) |
| plate-modes-fe | 0.04 | 3 (3 series each) | 49 s of solves (375,000 DOFs each by the half-turn), 2026-12-17 |
| tension-inclined, tension-inclined-energy | 0.00625 (a = 40 spacings) | 5 (shared; 2 + 1 series) | 445 s (921,600 DOFs each by the half-turn, at 45 degrees too since 2026-12-17; before, 1,843,200 there), 2026-12-17 |
| tension-centre, tension-edge | 0.0125 | 7 + 6 | 8 s + 9 s of solves and post-processing (25,600 / 51,200 DOFs, symmetry-reduced free plates; 43 s + 40 s when they were solved whole, 102,400 DOFs) |
| thin-navier, thin-navier-patch | 1/41, 1/101 (W = 1) | 8 + 8 | 14 s + 12 s (30,603 DOFs at 101 points: whole plates, odd point counts) |
| thin-crack, thin-crack-G | 0.05 ... 0.005 | 11 + 22 x 2 | 40 s + 128 s (two solves a G point) |
| kirsch, navier-point | R/20 ... R/5; 1/21 ... 1/81 | 3 (2 series) + 9 | 122 s (1,277,472 DOFs at R/dx = 20: measured on the whole plate, now solved on the quarter) + 5 s |
| bowie, bending-hole | R/40, R/20; R/10 ... R/40 | 11 x 2 + 6 | 468 s + 125 s (quarter plates; the one-crack ones half) |
The first eleven cases took 747 s in one process and 495 s with `--workers 2` (docs/scaling.md: the same values);
the whole suite (21 cases), re-run on 2026-12-17 after the removal of the uniform field along the crack, 938 s with
`--workers 2`; the whole suite (24 cases: kirsch-rim, bending-hole-rim and free-edge added), re-run on 2026-12-24
03:37-04:03 UTC after issue 28's second-order recovery and free-edge profile, 1527 s in one process on the shared
machine (other jobs running); the tables below are that run's (every value within 0.063 % of the 2026-12-17 run's,
the largest change at 4.1 2a/W = 0.9), the wall times above the earlier single-process ones;
`pd-implicit validate --quick` takes about 30 s without the four growth cases, which add about 35 s of CPU (each a
growth run of 4-7 solves; 2026-12-24, measured one by one at load 9-10: 7-15 s of CPU a case). The per-solve times are in each table (column s: solve plus
fracture post-processing).
"""


def summary() -> str:
    lines = ["\n## Summary\n\n| case | section / figure | reference | max abs. rel. error | checks passed |\n"
             "|---|---|---|---|---|\n"]
    for name, case in suite.CASES.items():
        path = os.path.join(RESULTS, f"{name}.csv")
        if not os.path.exists(path):
            lines.append(f"| {name} | {case.section} {case.figure_style} | - | not run | - |\n")
            continue
        rows = suite.read_rows(path)
        errs = [abs(r["rel_err"]) for r in rows if r["rel_err"] == r["rel_err"]]
        chk = suite.evaluate(case, rows, False)
        ref = ("Sosa & Eischen via seed Table 1" if name.startswith("4.1") else
               "Tada, Paris & Irwin (closed form)" if name.startswith("tension") else
               "Mindlin FE of the same plate (computed)" if name in ("4.4-F1", "4.4-conv") else
               "Navier + Mindlin (closed form)" if name in ("thin-navier", "thin-navier-patch", "navier-point") else
               "Kirsch (closed form)" if name in ("kirsch", "kirsch-rim") else
               "uniform stress along a free edge (closed form)" if name == "free-edge" else
               "FE of the same plate (computed)" if name in ("bowie", "bending-hole", "bending-hole-rim") else
               "the same plate on a fine grid, h/dx >= 1 (computed)" if name == "thin-crack" else
               "the model's energy release rate (computed)" if name == "thin-crack-G" else
               "maximum hoop stress (closed form)" if name == "growth-inclined" else
               "quadrature with Feddersen's K (handbook)" if name == "growth-paris" else
               "straight growth (exact)" if name == "growth-bowie" else suite.NO_REFERENCE)
        dx = ", ".join(sorted({f"{r['spacing']:g}" for r in rows}, key=float))
        lines.append(f"| {name} (dx = {dx}) | {case.section} {case.figure_style} | {ref} | "
                     f"{f'{max(errs):.2%} ({len(errs)} points)' if errs else '-'} | "
                     f"{sum(ok for _, ok in chk)} / {len(chk)} |\n")
    lines.append("\nFor comparison, the seed's own PD values in Table 1 are up to 2.2 % off Sosa & Eischen "
                 "(0.467 ... 0.570 against 0.457 ... 0.566, their Table 1); the 4.1-conv maximum is at the coarsest "
                 "spacing (0.05 mm). At the paper's dx = 0.00625 our 4.1 errors are 0.2-1.2 %: the paper "
                 "reports below 1 % there; 2a/W = 0.2 (1.16 %) is just above it. The 4.4-conv maximum (3.9 %) is at "
                 "dx = 0.08; at 0.02 it is 0.5-0.9 %. 4.4: the F1 of the finite plate converges to its Mindlin FE; "
                 "the seed's infinite-plate curve differs from that plate by -1.6 % / +0.75 % (nu = 0.3 / 0) at "
                 "h/a = 1 (section 4.4 below, docs/fracture.md).\n")
    return "".join(lines)


def main():
    out = [HEAD, summary(), RUNS]
    for title, cases, prose in SECTIONS:
        out.append(f"\n## {title}\n{prose}")
        for name in cases:
            case = suite.CASES[name]
            path = os.path.join(RESULTS, f"{name}.csv")
            out.append(f"\n### `{name}`: {case.title}\n")
            if not os.path.exists(path):
                out.append("Not run at full resolution yet (`pd-implicit validate " + name + "`).\n")
                continue
            out.append(f"\n![{name}](figures/validate_{name}.png)\n\n")
            out.append(suite.md_table(path))
            rows = suite.read_rows(path)
            suite.figure(dict(case=case, rows=rows), os.path.join(ROOT, "docs", "figures", f"validate_{name}.png"))
            out.append("\nChecks (re-evaluated from the CSV):\n\n" + "".join(
                f"- {'PASS' if ok else '**FAIL**'} {text}\n" for text, ok in suite.evaluate(case, rows, False)))
            if case.band is not None:
                out.append(f"\nQuick-mode band: |rel. err| <= {case.band:.0%} ({case.band_reason}).\n")
            if case.notes:
                out.append(f"\n{case.notes}\n")
    with open(DOC, "w") as fh:
        fh.write("".join(out))
    print(DOC)


if __name__ == "__main__":
    main()
