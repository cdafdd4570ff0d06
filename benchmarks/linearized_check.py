"""Evidence about the paper's segment PQ and the quality of the linearized U^-1 (gamma = 0.011).

Run: ``NUMBA_CACHE_DIR=... python benchmarks/linearized_check.py`` (a few seconds on one core).
Prints:

1. T^-1(D) across PQ: for theta1- along PQ, the band of theta1'- whose image T(.) takes >= 1 step,
   where each reading of the line PQ falls relative to it, and the C2 range across the band;
2. for each reading of the line (see ``walker.linearized.segment_pq``): the part of the line (extended
   beyond PQ) inside T^-1(D), the fraction of PQ inside, the (C1, C2) ranges and a line fit C1(C2);
3. the linearized solution along PQ (Figs. 10-12: Delta, phi, K, d, ratio) against the paper's claims,
   for the default and the "post" readings;
4. the linearized Delta against the true step time from the linearized start points (nonlinear flow);

then writes them as tables into ``docs/benchmarks.md`` (section ``linearized``; ``--no-write``: print
only).
"""

from __future__ import annotations

import argparse

import numpy as np
from _report import markdown_table, write_section

import walker
from walker import linearized as lin

GAMMA = lin.PQ_GAMMA
READINGS = ("swapped", "post", "pre")


def in_t_inv_d(theta1_h, dtheta1_h, gamma=GAMMA):
    """True where the pre-impact point (theta1-, theta1'-) of H is in T^-1(D)."""
    th = np.asarray(theta1_h, dtype=float)
    steps = walker.count_steps(-th, np.asarray(dtheta1_h) * np.cos(2.0 * th), gamma, 1)[0]
    return steps >= 1


def line_points(x, reading):
    """(theta1-, theta1'-) of the line y = 0.86 x - 0.037 under a reading, for any x (not only PQ)."""
    y = lin.PQ_SLOPE * x + lin.PQ_INTERCEPT
    if reading == "swapped":
        return y, x / np.cos(2 * y)
    if reading == "post":
        return x, y / np.cos(2 * x)
    return x, y


def runs(x, mask):
    m = np.r_[0, mask.astype(int), 0]
    d = np.diff(m)
    return [
        (round(x[a], 4), round(x[b - 1], 4))
        for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0], strict=True)
    ]


def report_solution(r, label, rows):
    """Print the linearized solution along PQ under one reading; append its summary row to ``rows``."""
    b = r["on_branch"]
    print(f"3. linearized solution along PQ ('{label}' reading): {b.sum()}/{b.size} points on the branch")
    for i in range(0, r["C2"].size, 25):
        print(
            f"  C2={r['C2'][i]:+.5f} C1={r['C1'][i]:+.4f} Delta={r['delta'][i]:.4f} phi={r['phi'][i]:.4f}"
            f" K={r['K'][i]:.4f} theta1(-D)={r['theta1_start'][i]:.4f}"
            f" theta1'(-D)={r['dtheta1_start'][i]:+.4f} d={r['d'][i]:.4f} ratio={r['ratio'][i]:.4f}"
            f"{'' if b[i] else '  (off branch)'}"
        )
    o = np.argsort(r["C2"][b])
    c2, d, K, phi = r["C2"][b][o], r["d"][b][o], r["K"][b][o], r["phi"][b][o]
    print(
        f"  on the branch: C2 in [{c2.min():.5f}, {c2.max():.5f}] (paper 0.0038..0.075);"
        f" phi in [{phi.min():.3f}, {phi.max():.3f}] (pi/2..3pi/2 = 1.571..4.712);"
        f" ratio in [{r['ratio'][b].min():.3f}, {r['ratio'][b].max():.3f}] (paper 0.95..1.16)"
    )
    print(
        f"  K minimum {K.min():.4f} at phi={phi[np.argmin(K)]:.3f} (paper: ~pi) C2={c2[np.argmin(K)]:.5f};"
        f" d minimum {d.min():.4f} at C2={c2[np.argmin(d)]:.5f}"
        f" ({'interior: U-shaped' if 0 < np.argmin(d) < d.size - 1 else 'at an end: monotone'})"
    )
    sol = lin.LinearizedSolution(*(r[k] for k in lin.LinearizedSolution._fields))
    res = lin.residuals(r["C1"], r["C2"], GAMMA, sol)
    print(f"  max |residual| of the five equations: {np.nanmax(np.abs(res)):.2e}")
    rows.append(
        (
            label,
            f"{b.sum()}/{b.size}",
            f"[{c2.min():.5f}, {c2.max():.5f}]",
            f"[{phi.min():.3f}, {phi.max():.3f}]",
            f"[{r['ratio'][b].min():.3f}, {r['ratio'][b].max():.3f}]",
            f"{K.min():.4f} at phi = {phi[np.argmin(K)]:.3f}",
            f"{d.min():.4f} at C2 = {c2[np.argmin(d)]:.5f}",
            f"{np.nanmax(np.abs(res)):.2e}",
        )
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--no-write", dest="write", action="store_false", help="print only (no section in docs/benchmarks.md)"
    )
    args = ap.parse_args(argv)
    md, rows = [], []
    print("1. T^-1(D) band in theta1'- along PQ (grid step 0.0005)")
    dgrid = np.arange(-0.7, -0.05, 0.0005)
    for th in np.linspace(lin.PQ_THETA1[0], lin.PQ_THETA1[1], 7):
        m = in_t_inv_d(np.full_like(dgrid, th), dgrid)
        line = lin.PQ_SLOPE * th + lin.PQ_INTERCEPT
        print(
            f"  theta1-={th:+.4f}: band [{dgrid[m].min():+.4f}, {dgrid[m].max():+.4f}]  'pre' {line:+.4f}"
            f"  'post' {line / np.cos(2 * th):+.4f}  W^cu {2 * np.sin((th - GAMMA) / 2):+.4f}"
        )
        rows.append(
            (
                f"{th:+.4f}",
                f"[{dgrid[m].min():+.4f}, {dgrid[m].max():+.4f}]",
                f"{line:+.4f}",
                f"{line / np.cos(2 * th):+.4f}",
                f"{2 * np.sin((th - GAMMA) / 2):+.4f}",
            )
        )
    md.append(
        "**1.** T^-1(D) across PQ: the band of theta1'- (grid step 0.0005) whose image takes a step, and "
    )
    md.append("where each reading of the line PQ lies at that theta1-:\n\n")
    header = ("theta1-", "T^-1(D) band in theta1'-", "'pre' line", "'post' line", "W^cu")
    md.append(markdown_table(header, rows) + "\n\n")
    for th in lin.PQ_THETA1:
        m = in_t_inv_d(np.full_like(dgrid, th), dgrid)
        c1, c2 = lin.c1_c2(th, dgrid[m], GAMMA)
        print(
            f"  across T^-1(D) at theta1-={th:+.3f}: C2 in [{c2.min():+.5f}, {c2.max():+.5f}],"
            f" C1 in [{c1.min():+.4f}, {c1.max():+.4f}]"
        )
        md.append(
            f"- across T^-1(D) at theta1- = {th:+.3f}: C2 in [{c2.min():+.5f}, {c2.max():+.5f}],"
            f" C1 in [{c1.min():+.4f}, {c1.max():+.4f}]\n"
        )

    print(
        "2. the readings of y = 0.86 x - 0.037 against T^-1(D) (scan step 1e-4 in x, PQ: -0.364 < x < -0.199)"
    )
    x = np.arange(-0.45, -0.10, 1e-4)
    on_pq = (x > lin.PQ_THETA1[0]) & (x < lin.PQ_THETA1[1])
    rows = []
    for reading in READINGS:
        m = in_t_inv_d(*line_points(x, reading))
        C1, C2 = lin.c1_c2(*lin.segment_pq(GAMMA, 2001, reading=reading), GAMMA)
        slope, icpt = np.polyfit(C2, C1, 1)
        print(f"  {reading:8s} inside for x in {runs(x, m)}; fraction of PQ inside {m[on_pq].mean():.3f}")
        print(
            f"           on PQ: C1 in [{C1.min():+.4f}, {C1.max():+.4f}],"
            f" C2 in [{C2.min():+.5f}, {C2.max():+.5f}],"
            f" fit C1 = {icpt:+.4f} {slope:+.2f} C2"
        )
        rows.append(
            (
                reading,
                ", ".join(f"[{a}, {b}]" for a, b in runs(x, m)),
                f"{m[on_pq].mean():.3f}",
                f"[{C1.min():+.4f}, {C1.max():+.4f}]",
                f"[{C2.min():+.5f}, {C2.max():+.5f}]",
                f"C1 = {icpt:+.4f} {slope:+.2f} C2",
            )
        )
    print("  (paper: C1 = -0.2 + 13.3 C2, 0.0038 < C2 < 0.075, -0.45 < C1 < -0.22)")
    ends = np.array(lin.PQ_THETA1)
    t2 = lin.PQ_SLOPE * ends + lin.PQ_INTERCEPT
    print(f"  x=theta1'-, y=theta1- (swapped, without the jump): ends in T^-1(D) {in_t_inv_d(t2, ends)}")
    md.append(
        "\n**2.** The readings of the line y = 0.86 x - 0.037 against T^-1(D) (x scanned in steps of 1e-4;"
    )
    md.append(" PQ is -0.364 < x < -0.199). Paper: C1 = -0.2 + 13.3 C2, 0.0038 < C2 < 0.075,")
    md.append(" -0.45 < C1 < -0.22.\n\n")
    header = ("reading", "x inside T^-1(D)", "fraction of PQ inside", "C1 on PQ", "C2 on PQ", "line fit")
    md.append(markdown_table(header, rows) + "\n\n")

    r = lin.along_segment(GAMMA, 201)
    rows = []
    report_solution(r, "swapped", rows)
    report_solution(lin.along_segment(GAMMA, 201, reading="post"), "post", rows)
    md.append(
        "**3.** The linearized solution along PQ (201 points) against the paper's claims (C2 0.0038..0.075,"
    )
    md.append(" phi in pi/2..3pi/2, ratio 0.95..1.16, K smallest near phi = pi):\n\n")
    header = ("reading", "on the branch", "C2", "phi", "ratio", "K smallest", "d smallest", "max residual")
    md.append(markdown_table(header, rows) + "\n\n")

    print("4. linearized Delta vs the true step from P'Q' (nonlinear flow, 'swapped' reading)")
    chk = lin.nonlinear_check(
        r["theta1_start"], r["dtheta1_start"], r["delta"], r["theta1_h"], r["dtheta1_h"], GAMMA
    )
    for i in range(0, 201, 20):
        print(
            f"  C2={r['C2'][i]:+.5f} Delta={r['delta'][i]:.4f} true={chk['step_time'][i]:.4f}"
            f" end=({chk['theta1_end'][i]:+.4f}, {chk['dtheta1_end'][i]:+.4f})"
            f" target=({r['theta1_h'][i]:+.4f}, {r['dtheta1_h'][i]:+.4f})"
            f" |err|={chk['end_error'][i]:.4f} fall={chk['fall'][i]}"
        )
    b = r["on_branch"]
    stepped = b & (chk["fall"] == 0)
    rel = np.abs(chk["delta_error"][stepped]) / r["delta"][stepped]
    summary = (
        f"on the branch: {stepped.sum()}/{b.sum()} linearized start points take a true step;"
        f" relative step-time error median {np.median(rel):.3f}, max {rel.max():.3f};"
        f" end-point error median {np.median(chk['end_error'][stepped]):.4f},"
        f" max {chk['end_error'][stepped].max():.4f} rad"
    )
    print("  " + summary)
    md.append(
        "**4.** The linearized Delta against the true step from P'Q' (nonlinear flow, 'swapped' reading): "
    )
    md.append(summary)
    fell = b & (chk["fall"] != 0)
    if fell.any():
        falls = (
            f"falls (codes {sorted(set(chk['fall'][fell].tolist()))}) for C2 >= {r['C2'][fell].min():.5f},"
            f" theta1(-D) >= {r['theta1_start'][fell].min():.3f}:"
            " the linearization is poor far from the saddle"
        )
        print("  " + falls)
        md.append("; " + falls)
    md.append(".\n")
    if args.write:
        title = "The linearized U^-1 along the segment PQ (gamma = 0.011)"
        print("wrote", write_section("linearized", title, "".join(md)))


if __name__ == "__main__":
    main()
