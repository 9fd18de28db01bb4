"""Survival of the time to the target for one setting of tuning-3s.txt.

Usage: python3 survival.py LABEL SAMPLES FILE...   (LABEL as in the first column, e.g. "pk:";
SAMPLES: comma-separated sample names, as after "## sample", or "all")

Prints the share of seeds still short of the target after t seconds and the rate at which
they reach it between consecutive t: -ln(S(t2)/S(t1)) / (t2 - t1). Misses count as never.
"""
import sys, math
pat = sys.argv[1]; samples = sys.argv[2].split(','); t = []
for f in sys.argv[3:]:
    sample = None
    for l in open(f):
        if l.startswith('## sample'): sample = l.split()[-1]
        if l.startswith('#'): continue
        if samples != ['all'] and sample not in samples: continue
        p = l.split()
        if ' '.join(p[:-4]) != pat: continue
        t.append(float(p[-2]) if p[-1] == 'True' else math.inf)
n = len(t); print(f"{n} seeds; mean {sum(min(x,3) for x in t)/n:.3f} s; median {sorted(t)[n//2]:.3f} s")
prev = None
for th in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5]:
    s = sum(x > th for x in t) / n
    rate = '' if prev is None or s == 0 or prev[1] == 0 else f"{-math.log(s/prev[1])/(th-prev[0]):.1f}"
    print(f"{th:4.1f} s: {s:7.4f} ({sum(x > th for x in t)} seeds) rate {rate}")
    prev = (th, s)
