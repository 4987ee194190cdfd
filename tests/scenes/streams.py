"""Test scene: two uniform streams of water without gravity crossing overtopping lines
(``tests/test_overtopping.py``): dx [m] spacing, U [m/s] the streams' speed."""
import wsph


def build(dx=0.01, U=0.5, t_end=0.2):
    """dx [m] spacing, U [m/s] speed of the streams, t_end [s]. A layer z in [0.1, 0.15] moves at
    +U and one z in [0.4, 0.45] at -U, both uniform at rho0 (no force acts: an exact steady state);
    lines at x = 0.3 (inside both) with crests at 0.12 (three rows of the lower layer and all of
    the upper) and 0.3 (the upper only), and one at x = 0.75 that nothing reaches."""
    sc = wsph.Scene(name="streams", dx=dx, t_end=t_end, gravity=0.0, expected_speed=U)
    sc.fluid_block(0.0, 0.5, 0.1, 0.15, velocity=(U, 0.0), hydrostatic=False, label="low")
    sc.fluid_block(0.1, 0.6, 0.4, 0.45, velocity=(-U, 0.0), hydrostatic=False, label="high")
    sc.overtopping("both", 0.3, 0.12).overtopping("upper", 0.3, 0.3).overtopping("far", 0.75, 0.0)
    sc.set_probes(every=dx / U)
    sc.set_output(every=t_end / 2, vtk=False, usd=False, figures=0)
    return sc
