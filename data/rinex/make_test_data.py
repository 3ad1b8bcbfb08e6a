#!/usr/bin/env python3
"""Rebuild the real-data fixtures in data/rinex/ from the Debian source package of rtklib.

    apt-get source --download-only rtklib      (needs a deb-src entry; see README.md)
    tar xJf rtklib_2.4.3.b34+dfsg.orig.tar.xz rtklib/test/data/rinex/brdc1820.10n \
                                               rtklib/test/data/sp3/igs15904.sp3
    python3 make_test_data.py rtklib/test/data/rinex/brdc1820.10n rtklib/test/data/sp3/igs15904.sp3

Writes brdc1820_1200.rnx (RINEX 3.04 GPS NAV: for every PRN the one broadcast record of the
IGS merged 2010-07-01 file whose Toe is closest to 12:00:00 GPST) and igs15904_1100_1300.sp3
(the IGS final orbit header and its epochs 11:00..13:00 GPST). The conversion is a pure layout
change (RINEX 2.10 -> 3.04 columns, D -> E exponents): every number keeps its original digits.
"""
import sys

TARGET_TOE = 4 * 86400 + 12 * 3600  # Thursday 2010-07-01 12:00:00 GPST, week 1590


def read_rinex2_nav(path):
    lines = open(path).read().splitlines()
    i = next(k for k, l in enumerate(lines) if l[60:].startswith("END OF HEADER")) + 1
    header = lines[:i]
    recs = []
    while i + 8 <= len(lines):
        recs.append(lines[i:i + 8])
        i += 8
    return header, recs


def fields(line, first, n):
    return [line[first + 19 * k:first + 19 * (k + 1)] for k in range(n)]


def main():
    nav2, sp3 = sys.argv[1], sys.argv[2]
    header, recs = read_rinex2_nav(nav2)
    best = {}
    for r in recs:
        prn = int(r[0][0:2])
        toe = float(r[3][3:22].replace("D", "E"))
        d = abs(toe - TARGET_TOE)
        if prn not in best or d < best[prn][0]:
            best[prn] = (d, r)
    alpha = beta = None
    for l in header:
        if "ION ALPHA" in l[60:]:
            alpha = l[2:50]
        if "ION BETA" in l[60:]:
            beta = l[2:50]
    out = []
    lab = lambda text, label: f"{text:<60}{label}"
    out.append(lab("     3.04           N: GNSS NAV DATA    G: GPS", "RINEX VERSION / TYPE"))
    out.append(lab("make_test_data.py   navmc               20250101 000000 UTC", "PGM / RUN BY / DATE"))
    for c in ["Converted layout-only from RINEX 2.10 brdc1820.10n (IGS", "merged broadcast ephemeris, CDDIS, 2010-07-01), as shipped",
              "in rtklib_2.4.3.b34+dfsg.orig.tar.xz test/data/rinex/.", "One record per PRN: Toe closest to 2010-07-01 12:00 GPST."]:
        out.append(lab(c, "COMMENT"))
    def num12(s):  # 0.4657D-08 style (F12.4 in RINEX 2) -> RINEX 3 D12.4
        return f"{float(s.replace('D', 'E')):12.4E}"
    a = [alpha[12 * k:12 * (k + 1)] for k in range(4)]
    b = [beta[12 * k:12 * (k + 1)] for k in range(4)]
    out.append(lab("GPSA " + "".join(num12(x) for x in a), "IONOSPHERIC CORR"))
    out.append(lab("GPSB " + "".join(num12(x) for x in b), "IONOSPHERIC CORR"))
    out.append(lab("    15", "LEAP SECONDS"))
    out.append(lab("", "END OF HEADER"))
    for prn in sorted(best):
        r = best[prn][1]
        l0 = r[0]
        yy, mo, dd, hh, mi = (int(l0[3 + 3 * k:5 + 3 * k]) for k in range(5))
        ss = float(l0[17:22])
        clk = fields(l0, 22, 3)
        out.append(f"G{prn:02d} {2000 + yy:04d} {mo:02d} {dd:02d} {hh:02d} {mi:02d} {int(round(ss)):02d}" +
                   "".join(f.replace("D", "E") for f in clk))
        for l in r[1:]:
            f = [x for x in fields(l, 3, 4)]
            out.append("    " + "".join(x.replace("D", "E") for x in f).rstrip())
    open("brdc1820_1200.rnx", "w").write("\n".join(out) + "\n")

    keep, on = [], True
    for l in open(sp3).read().splitlines():
        if l.startswith("*"):
            hh = int(l[14:16])
            mi = int(l[17:19])
            on = (11 * 60) <= hh * 60 + mi <= 13 * 60
        if l.startswith("EOF"):
            on = True
        if not l.startswith("*") and not l.startswith("P") and not l.startswith("V") and not l.startswith("EOF"):
            keep.append(l)  # header
        elif on:
            keep.append(l)
    open("igs15904_1100_1300.sp3", "w").write("\n".join(keep) + "\n")


if __name__ == "__main__":
    main()
