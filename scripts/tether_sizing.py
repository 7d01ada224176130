#!/usr/bin/python3
"""Tether sizing (thesis 7.3, docs/power.md): table 7.1 and figures 7.2 and 7.3 for a twin copper
tether of a given length and supply voltage, and the gauge for a power and copper-mass budget.

  /usr/bin/python3 scripts/tether_sizing.py                      # thesis: 10 m, 48 V, 500 W, 100 g
  /usr/bin/python3 scripts/tether_sizing.py --length 15 --voltage 60 --power 400 --mass 150
  /usr/bin/python3 scripts/tether_sizing.py --plots docs/img     # also the two figures as PNG

Equations (the C++ in src/power/tether.cpp is the same):
  M_c = rho_c A_c l_c          (7.1)  copper mass, l_c = 2 x length (twin wire)
  R_c = rho_Omega l_c / A_c    (7.2)  loop resistance
  P_o = V_i^2 / (4 R_c)        (7.3)  most power into a matched load (at V_i / 2)
  P_lock = V_min (V_i - V_min) / R_c  the most above the converter's input lockout V_min
"""
import argparse
import os
import sys

# SWG -> cross-section [mm^2], with the thesis' own ohm and gram columns for 20 m (table 7.1).
TABLE_7_1 = [
    (10, 8.30, 0.0416, 1482), (11, 6.82, 0.0506, 1216), (12, 5.48, 0.063, 978), (13, 4.29, 0.0804, 766),
    (14, 3.24, 0.1064, 578), (15, 2.63, 0.1312, 468), (16, 2.08, 0.1662, 370), (17, 1.59, 0.218, 284),
    (18, 1.17, 0.296, 208), (19, 0.811, 0.426, 145), (20, 0.657, 0.526, 117), (21, 0.519, 0.664, 93.6),
    (22, 0.397, 0.868, 70.8), (23, 0.292, 1.182, 52.0), (24, 0.245, 1.406, 43.8), (25, 0.203, 1.702, 36.2),
    (26, 0.164, 2.1, 29.2), (27, 0.136, 2.54, 24.4), (28, 0.111, 3.1, 19.8), (29, 0.094, 3.68, 16.7),
    (30, 0.078, 4.42, 13.9), (31, 0.068, 5.06, 12.2), (32, 0.059, 5.84, 10.5), (33, 0.051, 6.8, 9.04),
    (34, 0.043, 8.04, 7.66), (35, 0.036, 9.64, 6.38)]
MM2 = 1e-6


def copper_mass(area, conductor_length, density):
    return density * area * conductor_length  # thesis (7.1)


def wire_resistance(area, conductor_length, resistivity):
    return resistivity * conductor_length / area  # thesis (7.2)


def max_transfer_power(voltage, resistance):
    return voltage * voltage / (4.0 * resistance)  # thesis (7.3)


def max_power_above(voltage, resistance, v_min):
    if v_min <= voltage / 2:
        return max_transfer_power(voltage, resistance)
    return max(0.0, v_min * (voltage - v_min) / resistance)


def size(args):
    """Rows (swg, area mm^2, R ohm, mass kg, P_o W, P_lock W, thesis R, thesis g) for the tether."""
    l_c = 2.0 * args.length
    rows = []
    for swg, area_mm2, r_thesis, g_thesis in TABLE_7_1:
        a = area_mm2 * MM2
        r = wire_resistance(a, l_c, args.resistivity)
        rows.append((swg, area_mm2, r, copper_mass(a, l_c, args.density), max_transfer_power(args.voltage, r),
                     max_power_above(args.voltage, r, args.lockout), r_thesis, g_thesis))
    return rows


def recommend(rows, args):
    """Gauges meeting both budgets; the lightest of them, plus the next heavier one when the
    lightest meets the power with less than `margin` to spare (the resistivity and the actual
    cross-section vary by a few per cent)."""
    feasible = [r for r in rows if r[3] <= args.mass * 1e-3 and r[4] >= args.power]
    if not feasible:
        return feasible, []
    lightest = max(feasible, key=lambda r: r[0])
    picks = [lightest]
    if lightest[4] < (1.0 + args.margin) * args.power:
        heavier = [r for r in feasible if r[0] == lightest[0] - 1]
        picks = heavier + picks
    return feasible, picks


def print_table(rows, args):
    print(f"Table 7.1 for a {args.length:g} m twin tether ({2 * args.length:g} m of copper), rho = {args.resistivity:g} ohm m, "
          f"{args.density / 1000:g} g/cm^3, {args.voltage:g} V:")
    print("| SWG | A [mm^2] | R [ohm] (7.2) | thesis R | mass [g] (7.1) | thesis g | P_o [W] (7.3) | P above "
          f"{args.lockout:g} V [W] |")
    print("|---|---|---|---|---|---|---|---|")
    same_length = abs(args.length - 10.0) < 1e-9
    for swg, area, r, m, p, p_lock, r_t, g_t in rows:
        rt = f"{r_t:g}" if same_length else "-"
        gt = f"{g_t:g}" if same_length else "-"
        print(f"| {swg} | {area:g} | {r:.4g} | {rt} | {m * 1e3:.4g} | {gt} | {p:.4g} | {p_lock:.4g} |")


def plots(rows, args, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    swg = [r[0] for r in rows]
    mass_g = [r[3] * 1e3 for r in rows]
    power = [r[4] for r in rows]
    power_lock = [r[5] for r in rows]
    tag = f"{args.length:g} m twin tether ({2 * args.length:g} m copper)"

    def bar_figure(values, ok, bar_label, limit, limit_label, ylabel, title, name, extra=None):
        """Bars per gauge, green where the budget is met, the budget as a dashed line."""
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.bar(swg, values, color=["tab:green" if o else "tab:gray" for o in ok], label=bar_label)
        if extra:
            extra(ax)
        ax.axhline(limit, color="r", ls="--", lw=1, label=limit_label)
        ax.set_yscale("log")
        ax.set_xlabel("SWG")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        path = os.path.join(out_dir, name)
        fig.savefig(path, dpi=110)
        return path

    p72 = bar_figure(mass_g, [m <= args.mass for m in mass_g], "M_c (7.1)", args.mass, f"{args.mass:g} g budget",
                     "copper mass [g]", f"Figure 7.2: copper mass, {tag}", "power_fig7_2_tether_mass.png")
    p73 = bar_figure(power, [p >= args.power for p in power], "P_o = V^2 / 4R (7.3)", args.power,
                     f"{args.power:g} W required", "maximum output power [W]",
                     f"Figure 7.3: tether output power at {args.voltage:g} V, {tag}", "power_fig7_3_tether_power.png",
                     lambda ax: ax.plot(swg, power_lock, "k.-", lw=1,
                                        label=f"above the converter's {args.lockout:g} V lockout"))
    return p72, p73


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--length", type=float, default=10.0, help="[m] tether length (one way)")
    ap.add_argument("--voltage", type=float, default=48.0, help="[V] ground supply")
    ap.add_argument("--power", type=float, default=500.0, help="[W] required maximum output (7.3)")
    ap.add_argument("--mass", type=float, default=100.0, help="[g] copper mass budget")
    ap.add_argument("--resistivity", type=float, default=1.68e-8, help="[ohm m] (thesis 7.3)")
    ap.add_argument("--density", type=float, default=8960.0, help="[kg/m^3] (thesis 7.3)")
    ap.add_argument("--lockout", type=float, default=36.0, help="[V] converter input lockout (shown, not a criterion)")
    ap.add_argument("--margin", type=float, default=0.05, help="power margin below which one heavier gauge is added")
    ap.add_argument("--plots", metavar="DIR", help="write figures 7.2 and 7.3 as PNG to DIR")
    args = ap.parse_args(argv)
    for name in ("length", "voltage", "power", "mass", "resistivity", "density"):
        if not getattr(args, name) > 0:
            ap.error(f"--{name} must be > 0")
    rows = size(args)
    print_table(rows, args)
    feasible, picks = recommend(rows, args)
    print()
    if not feasible:
        print(f"no gauge in table 7.1 meets {args.power:g} W within {args.mass:g} g of copper: raise the voltage or "
              "the mass budget, or shorten the tether")
        return 1
    print("meet both budgets: SWG " + ", ".join(str(r[0]) for r in sorted(feasible, key=lambda r: r[0])))
    for r in picks:
        print(f"  SWG {r[0]}: {r[3] * 1e3:.1f} g, {r[2]:.3f} ohm, P_o {r[4]:.1f} W "
              f"({100 * (r[4] / args.power - 1):+.1f} %), {r[5]:.0f} W above {args.lockout:g} V")
    span = "-".join(str(r[0]) for r in sorted(picks, key=lambda r: r[0]))
    print(f"recommended: SWG {span}")
    if args.plots:
        for p in plots(rows, args, args.plots):
            print("wrote", p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
