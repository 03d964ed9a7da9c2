"""The numbers and the picture of docs/loaded.md: the UR5's sag under its own weight and a cutting
wrench, compensation along the planning example's path, and a buckling hinge.

    python scripts/loaded_examples.py                  # print the numbers
    python scripts/loaded_examples.py --plot docs/loaded_buckling.png

tests/test_loaded_docs.py checks that docs/loaded.md quotes what :func:`numbers` prints.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

import stiffpin

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import plan_min_deflection as plan  # noqa: E402

#: The UR5 at the first point of the planning example's path, tool down (a joint solution of it).
UR5_Q = (-0.6417339066508105, -1.4832911070027776, 1.960713068052585, -2.0482175087015244, -1.5707953683013977, -2.212506270584054)
#: The buckling example: a rod of length L [m] on a hinge of stiffness k [N·m/rad].
HINGE_K, HINGE_L = 150.0, 0.8


def hinge_urdf(directory: Path, k: float | None = HINGE_K, length: float = HINGE_L, tip: float | None = None) -> Path:
    """A rigid rod of ``length`` [m] along x on a revolute spring ``k`` [N·m/rad] about z (a
    passive joint when ``k`` is None); with ``tip``, a 6-D spring of that stiffness [N/m and
    N·m/rad] in the rod at its tip, moving the tip frame (without it five twists of the tip are
    rigid). tests/test_loaded_closed_form.py uses it too."""
    hinge = '<joint name="hinge" passive="true"/>' if k is None else f'<joint name="hinge" stiffness="{k}"/>'
    spring = "" if tip is None else (f'<spring name="tip_flex" link="rod"><origin xyz="{length} 0 0"/>'
                                     f'<stiffness diagonal="{" ".join([repr(float(tip))] * 6)}"/></spring>')
    text = f"""<?xml version="1.0"?>
<robot name="hinge">
  <link name="base"/>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="rod"/>
  <joint name="tip_joint" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="{length} 0 0"/></joint>
  <link name="tip"/>
  <stiffpin version="1">
    {hinge}
    {spring}
    <endpoint frame="tip"/>
  </stiffpin>
</robot>"""
    from stiffpin.io import atomic_write

    return atomic_write(Path(directory) / "hinge.urdf", text)


def numbers() -> dict:
    """The quoted numbers: UR5 sag and stiffness change, compensation, the hinge's critical load."""
    ur5 = stiffpin.load(ROOT / "models" / "ur5.stiffpin.xml")
    q = np.array(UR5_Q)
    weight = ur5.equilibrium(q, gravity=True, critical=True)
    cutting = ur5.equilibrium(q, wrench=plan.DEFAULT_WRENCH, critical=True)
    both = ur5.equilibrium(q, wrench=plan.DEFAULT_WRENCH, gravity=True)
    K0 = np.asarray(both.unloaded.stiffness)
    change = np.linalg.norm(both.tangent_stiffness - K0) / np.linalg.norm(K0)
    targets = np.array([pin.SE3(plan.TOOL_DOWN, p).homogeneous for p in plan.tool_path(12)])
    comp = ur5.compensate(targets, plan.DEFAULT_WRENCH, gravity=True, reference=q)
    with tempfile.TemporaryDirectory() as tmp:
        hinge = stiffpin.load(hinge_urdf(Path(tmp)))
        crit = hinge.equilibrium(wrench=[-0.5 * HINGE_K / HINGE_L, 0, 0, 0, 0, 0], critical=True).critical_load_factor
    return {
        "weight_sag_mm": 1e3 * weight.translation, "weight_dz_mm": 1e3 * weight.deflection[2],
        "weight_rotation_mrad": 1e3 * float(np.linalg.norm(weight.deflection[3:])),
        "weight_critical": weight.critical_load_factor,
        "cutting_sag_mm": 1e3 * cutting.translation, "cutting_critical": cutting.critical_load_factor,
        "both_sag_mm": 1e3 * both.translation, "stiffness_change_percent": 100 * change,
        "largest_spring": max(both.spring_deflections.items(), key=lambda kv: abs(kv[1]))[0],
        "compensation_max_correction_mm": 1e3 * float(comp.correction.max()),
        "compensation_max_miss_m": float(comp.position_error.max()),
        "hinge_critical_load_N": crit * 0.5 * HINGE_K / HINGE_L,
    }


def plot(path: str) -> None:
    """The rod on its hinge under axial load: its lateral stiffness up to the buckling load, and
    its hinge angle with a 1 % side load along the loading path, past the buckling load."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.optimize import brentq

    from stiffpin.io import atomic_write

    P_cr = HINGE_K / HINGE_L
    with tempfile.TemporaryDirectory() as tmp:
        robot = stiffpin.load(hinge_urdf(Path(tmp)))
        P = np.linspace(-1.0, 0.98, 45) * P_cr  # positive: compression; the path stops at P_cr
        lateral = [1.0 / robot.equilibrium(wrench=[-p, 0, 0, 0, 0, 0]).tangent_compliance[1, 1] for p in P]
        Pi = np.linspace(0.02, 1.4, 40) * P_cr
        angle = [robot.equilibrium(wrench=[-p, 0.01 * p, 0, 0, 0, 0]).spring_deflections["hinge"] for p in Pi]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    Pl = np.linspace(-1.0, 1.4, 100) * P_cr
    a.plot(P / P_cr, lateral, "o", ms=3, label="stiffpin: 1 / tangent compliance")
    a.plot(Pl / P_cr, HINGE_K / HINGE_L**2 - Pl / HINGE_L, "-", lw=1, label="k/L² − P/L")
    a.axhline(0, color="0.5", lw=0.8)
    a.axvline(1, color="r", lw=0.8, ls="--")
    a.set_xlabel("axial compression P / (k/L)  (negative: tension)")
    a.set_ylabel("lateral stiffness [N/m]")
    a.legend(fontsize=8)
    a.set_title("rod on a hinge: stiffness under axial load", fontsize=9)
    natural = [brentq(lambda t, p=p: HINGE_K * t - p * HINGE_L * (np.sin(t) + 0.01 * np.cos(t)), 0.0, np.pi - 1e-9) for p in Pl[Pl > 0]]
    b.plot(Pi / P_cr, angle, "o", ms=3, label="stiffpin: on the loading path")
    b.plot(Pl[Pl > 0] / P_cr, natural, "-", lw=1, label="closed form: kθ = PL (sin θ + 0.01 cos θ)")
    f = 0.01 * Pl[(Pl > 0) & (Pl < 0.95 * P_cr)]
    b.plot(f / 0.01 / P_cr, f * HINGE_L / (HINGE_K - 100 * f * HINGE_L), "--", lw=1, label="linear × 1/(1 − P/P_cr)")
    b.axvline(1, color="r", lw=0.8, ls="--")
    b.set_xlabel("P / P_cr")
    b.set_ylabel("hinge angle [rad] (side load 1 % of P)")
    b.legend(fontsize=8)
    b.set_title("imperfect rod: the natural branch past P_cr", fontsize=9)
    fig.tight_layout()
    atomic_write(path, writer=lambda tmp: fig.savefig(tmp, dpi=110))
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plot", metavar="PNG", help="write the buckling picture")
    args = p.parse_args(argv)
    for key, value in numbers().items():
        print(f"{key}: {value:.6g}" if isinstance(value, float) else f"{key}: {value}")
    if args.plot:
        plot(args.plot)
        print(f"picture written to {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
