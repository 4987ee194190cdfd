"""Walls at any angle: still water beside a turned body stays still, and a plate leaning on the bed
carries the hydrostatic loads (docs/design.md, "Ghosts": placement on the fluid's lattice, junctions).

1. Still water beside a square, a triangle and a plate 4 dx thick, turned by angles that are not
   multiples of 90 degrees (45: faces through lattice sites), with multi-node and, for the
   square, classical ghosts (the case's triangle and plate are thinner than 2R with water on
   opposite faces, where classical ghosts are refused before any step; tests/cases/turned_body.py:
   dx = H/20, c0 = 10 sqrt(2 g H)): every face's mean
   pressure over the second half within 1 % of rho0 g (H - z) at its probes (the weakly
   compressible column itself adds up to g H / (2 c0^2) = 0.25 %), no particle displaced more
   than dx/4, and the kinetic energy at the end below its value after the start (at t/10).
   Measured over 20 sqrt(H/g) = 3.5 s: faces within +0.17 to +0.27 %, displacements 0.07-0.08 dx,
   kinetic energy 2e-6 J/m at 0.35 s and 4e-7 to 1e-6 at 3.5 s, as beside the same square on
   lattice lines (1.3e-6 at 3.5 s). With the ghosts on the body's own lattice the turned square's
   kinetic energy grew from 3.6e-4 to 2.9e-3 J/m and particles moved 3.2 dx.
   The container's own wall at an angle: a bed sloping at 1:2, 1:3 and 40 degrees up to a shelf
   under water (tests/cases/sloping_bed.py), the same criteria on the slope's probes. Measured over
   3.5 s: the slope +0.29 % (probes +0.21 to +0.36 %), displacements 0.066 dx, kinetic energy
   7-8e-7 J/m at 0.7 s and 4-6e-7 at 3.5 s. Before the container had its contact layer (the water's
   sites within dx/4 of the slope were water, inside the wall contact's range) the 1:2 slope gave
   1.0e-2 J/m at 0.2 s, particles 0.62 dx from their places and probes -3.6 to +0.6 % within 1 s.
2. A plate 4 dx thick leaning 20-60 degrees either way on the bed, piercing the surface, water 0.3 m
   and 0.2 m deep on its sides (tests/cases/leaning_plate.py): no particle in it or through the
   bed, and the horizontal and vertical loads on each long face within 3 % of hydrostatics
   (``leaning_plate.hydrostatic_loads``), means over 0.5-1.0 s. (30 and -60 degrees at 0.2 s, with
   both wall models: tests/test_wall_contact.py.)
"""

import numpy as np
import pytest

from tests.cases import leaning_plate, sloping_bed
from tests.cases import turned_body as tb

FULL = tb.FULL_SPAN  # 3.5 s


def check_still(res):
    rows = res["rows"]
    assert res["inside"] == 0
    assert max(abs(e) for e in res["faces"]) < 0.01, res["faces"]
    assert max(d for _, _, d in rows) < 0.25, rows
    assert rows[-1][1] < rows[0][1], rows  # the start's kinetic energy decays


def test_still_water_beside_a_turned_square():
    """CI size: the square turned 37 degrees over 0.5 s (measured: faces +0.2 to +0.3 %, 0.04 dx)."""
    check_still(tb.still_water("square", 37.0, 0.5, samples=5))


@pytest.mark.validate
@pytest.mark.parametrize("kind, angle, ghosts", tb.CASES)
def test_still_water_beside_turned_bodies(kind, angle, ghosts):
    check_still(tb.still_water(kind, angle, FULL, ghosts))


def test_a_sloping_bed_takes_the_lattice_sites_of_its_contact_layer():
    """Water and the container's ghosts fill one lattice along a slope that cuts it: every site
    within R of the slope is water or a ghost, never both; the water keeps at least dx/4
    (CONTACT_RANGE dx) from the wall, and each ghost in that layer inside the container has a node,
    less than dx/4 outside the wall."""
    from wsph.bodies import CONTACT_RANGE
    from wsph.geometry import lattice_in_box
    from wsph.ghosts import ghost_blocks
    from wsph.kernels.ghosts import EMPTY_SLOT

    sc, _ = sloping_bed.build(26.565, 0.1)
    dx, cont = sc.dx, sc.container
    x, _, _ = sc.fluid_arrays()
    assert cont.wall_distance(x).min() >= CONTACT_RANGE * dx
    g = ghost_blocks(cont, sc.bodies, dx, sc.numerics().r_cut)[0]
    toe, top = sloping_bed.slope_ends(26.565)
    slope = cont.polygon.segment_distance(np.array([0.5 * (toe + top)])).argmin()
    lat = lattice_in_box((0.0, 0.0), (sloping_bed.L, sloping_bed.H), dx)
    near = lat[(cont.polygon.segment_distance(lat)[:, slope] < 3 * dx) & (lat[:, 0] > toe[0] + 3 * dx)
               & (lat[:, 0] < top[0] - 3 * dx)]
    key = lambda p: set(map(tuple, np.round(p / dx - 0.5).astype(int)))
    water, ghosts, sites = key(x), key(g.ref), key(near)
    assert not water & ghosts
    assert sites <= water | ghosts
    layer = cont.polygon.contains(g.ref) & (cont.wall_distance(g.ref) < CONTACT_RANGE * dx)
    assert layer.sum() >= 3
    served = g.sector[layer, 0] != EMPTY_SLOT
    assert served.all()
    nodes = g.node[layer, 0]
    assert not cont.polygon.contains(nodes).any()
    assert cont.wall_distance(nodes).max() < CONTACT_RANGE * dx


def test_still_water_over_a_sloping_bed():
    """CI size: the container's bed sloping 1:2 up to a shelf under water, over 0.5 s."""
    check_still(sloping_bed.still_water(26.565, 0.5, samples=5))


@pytest.mark.parametrize("velocity", ["shepard", "conditioned"])
def test_a_beach_at_1_in_2_holds_with_the_ghost_velocity_options(velocity):
    """The bed sloping 1:2 up past the surface (a beach: shoreline at x = 0.75 m), over 0.5 s with
    ``Numerics.ghost_velocity`` "shepard" or "conditioned". The start's disturbance at the shoreline
    (the tip particle pushed about 2 dx up the slope) decays instead of growing, nothing enters the
    bed, and the slope's probes under water read within rho g dx/4 of hydrostatic
    (``sloping_bed.beach_verdict``; measured: kinetic energy 3.2e-3 -> 1.7e-3 J/m with both,
    probes -2.6 to +0.3 % (0.084 dx of head) with "shepard", -3.6 to +0.3 % (0.115 dx) with
    "conditioned", the default). With the paper's MLS ghost velocity the same
    beach's kinetic energy grows a hundredfold from 0.3 s (docs/known-issues.md, "Walls at an
    angle")."""
    res = sloping_bed.still_water(26.565, 0.5, shelf=sloping_bed.BEACH_SHELF, samples=5, ghost_velocity=velocity)
    ke = [k for _, k, _ in res["rows"]]
    assert res["inside"] == 0
    assert max(ke) == ke[0] and ke[-1] < 0.75 * ke[0], ke
    holds, head = sloping_bed.beach_verdict(res)
    assert holds, (head, res)


@pytest.mark.validate
@pytest.mark.parametrize("velocity", ["shepard", "conditioned"])
@pytest.mark.parametrize("angle", sloping_bed.ANGLES)
def test_beaches_hold_with_the_ghost_velocity_options(angle, velocity):
    """The three slopes as beaches over 20 sqrt(H/g) with each ghost velocity option
    (``sloping_bed.beach_verdict``). Measured
    (CPU, 3.5 s): 1:2 probes -3.8 to +0.8 %, kinetic energy 1.6e-3 -> 3.9e-4 J/m, the tip 2.0 dx;
    1:3 -4.3 to +0.7 % (0.13 dx of head), 1.4e-3 -> 6.4e-4, 1.1 dx; 40 degrees -2.3 to +0.3 %, 9.5e-5 -> 9.9e-5,
    0.57 dx. With the conditioned velocity (MLS where the node's fit is well conditioned): 1:2
    -4.1 to +1.3 % (0.19 dx of head), 1.7e-3 -> 4.9e-4 J/m, 2.0 dx; 1:3 -4.0 to +2.0 % (0.22 dx),
    1.4e-3 -> 6.8e-4, 1.1 dx; 40 degrees -2.1 to +0.9 % (0.11 dx), 1.1e-4 -> 1.8e-4, 0.57 dx.
    With the paper's MLS velocity none holds: at 1:2 and 40 degrees the kinetic energy grows
    (1:2: a probe 1.74 dx of head off, particles 6.3 dx; 40: 1.5e-4 -> 2.0e-3 J/m), and at 1:3 a
    probe near the shoreline reads 0.258 dx of head off. The report's 1:10 beach
    (``sloping_bed.BEACH_ANGLES``) is not here: it holds with none (docs/known-issues.md, "Walls
    at an angle")."""
    res = sloping_bed.still_water(angle, FULL, shelf=sloping_bed.BEACH_SHELF, ghost_velocity=velocity)
    assert sloping_bed.beach_verdict(res)[0], res


def test_an_unknown_ghost_velocity_is_refused():
    from wsph import InputError
    from wsph.numerics import Numerics

    with pytest.raises(InputError, match="ghost_velocity must be one of"):
        Numerics(dx=sloping_bed.DX, ghost_velocity="linear")


@pytest.mark.validate
@pytest.mark.parametrize("angle", sloping_bed.ANGLES)
def test_still_water_over_sloping_beds(angle):
    check_still(sloping_bed.still_water(angle, FULL))


@pytest.mark.validate
@pytest.mark.parametrize("angle", leaning_plate.ANGLES)
def test_leaning_plate_carries_the_hydrostatic_loads(angle):
    res = leaning_plate.run(angle, leaning_plate.SPAN, loads_from=leaning_plate.LOADS_FROM)
    assert (res["most_inside"], res["first_inside"], res["first_out_of_band"]) == (0, None, None)
    for face, (fx, fz) in leaning_plate.hydrostatic_loads(angle).items():
        assert res["loads"][face][0] == pytest.approx(fx, rel=0.03)
        assert res["loads"][face][1] == pytest.approx(fz, rel=0.03)


def test_a_beachs_water_is_banded_by_its_still_water_depth():
    """``tools.studies.sloping_bed.depth_band_energies``: each particle in the band of the still
    water's depth over the bed at its x (flat bed, slope, shelf), the bands' energies summing to
    the whole kinetic energy."""
    from tools.studies.sloping_bed import DEPTH_BANDS, depth_band_energies

    angle, shelf, dx = 5.7106, sloping_bed.BEACH_SHELF, sloping_bed.DX
    x = np.array([0.1, sloping_bed.X_TOE + 1.0, sloping_bed.X_TOE + 2.65, sloping_bed.X_TOE + 2.95])
    depth = (sloping_bed.H - np.array([0.0, 0.1, 0.265, 0.295])) / dx  # tan = 0.1: 20, 13.3, 2.33, 0.33 dx
    assert np.allclose((sloping_bed.H - sloping_bed.bed_height(x, angle, shelf)) / dx, depth, atol=1e-3)
    d = {"x": x, "u": np.array([0.0, 0.1, 0.2, 0.3]), "w": np.array([0.0, 0.0, 0.1, 0.0]), "mass": np.full(4, 0.225)}
    bands = depth_band_energies(d, angle, shelf)
    assert [b for b, _, _, _ in bands] == list(DEPTH_BANDS)
    assert [n for _, n, _, _ in bands] == [1, 1, 0, 2]  # 0.33 dx: the film; 2.33 dx: the next band; 13.3, 20: deep
    ke = 0.5 * 0.225 * (d["u"] ** 2 + d["w"] ** 2)
    assert sum(e for _, _, e, _ in bands) == pytest.approx(ke.sum())
    assert bands[0][2] == pytest.approx(ke[3]) and bands[3][2] == pytest.approx(ke[0] + ke[1])
