#!/usr/bin/env python3
"""Solve one TSPLIB instance with peer solvers (LKH-3 via elkai, fast-tsp, OR-Tools) at given
wall-clock budgets, and print one CSV row per run with the cost recomputed in floating point
from the returned order.

Open paths use the dummy-node reduction: one extra node joined to every node at cost 0; the
closed tour is cut at the dummy. Integer-only solvers get scaled costs (largest arc to 1e6 for
LKH and OR-Tools; fast-tsp needs 16-bit symmetric costs, so the ATSP is turned into a 2n-node
symmetric instance with the Jonker-Volgenant transform).

usage: peers.py FILE --objective path|tour --peers lkh,fasttsp,ortools --budgets 1,10 --seeds 1
"""
import argparse
import sys
import time

import numpy as np


def read_tsplib(path):
    with open(path) as f:
        text = f.read().split()
    dim = None
    i = 0
    while i < len(text):
        tok = text[i].rstrip(":").upper()
        if tok == "DIMENSION":
            i += 1
            if text[i] == ":":
                i += 1
            dim = int(text[i])
        if tok == "EDGE_WEIGHT_SECTION":
            vals = np.array([float(x) for x in text[i + 1:i + 1 + dim * dim]])
            c = vals.reshape(dim, dim)
            np.fill_diagonal(c, 0.0)
            return c
        i += 1
    raise ValueError(f"{path}: no EDGE_WEIGHT_SECTION")


def with_dummy(c):
    n = c.shape[0]
    d = np.zeros((n + 1, n + 1))
    d[:n, :n] = c
    return d


def order_cost(c, order, objective):
    s = sum(c[order[k], order[k + 1]] for k in range(len(order) - 1))
    if objective == "tour":
        s += c[order[-1], order[0]]
    return float(s)


def cut_at(tour, node):
    k = tour.index(node)
    t = tour[k + 1:] + tour[:k]
    return t


def scaled(c, top):
    m = c.max()
    f = top / m if m > 0 else 1.0
    return np.rint(c * f).astype(np.int64)


def solve_lkh(w, budget, seed):
    import elkai._elkai as ek
    n = w.shape[0]
    iw = scaled(w, 1_000_000)
    big = 10_000_000
    rows = []
    for i in range(n):
        r = iw[i].copy()
        r[i] = big
        rows.append(" ".join(map(str, r)))
    params = f"RUNS = 1\nPROBLEM_FILE = :stdin:\nTIME_LIMIT = {budget}\nSEED = {seed}\nMAX_TRIALS = 100000000\n"
    problem = f"TYPE : ATSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n" + "\n".join(rows) + "\nEOF\n"
    tour = ek.solve_problem(params, problem)
    return [t - 1 for t in tour]


def solve_fasttsp(w, budget, seed):
    import fast_tsp
    n = w.shape[0]
    s = scaled(w, 15_000)
    m = 20_000
    big = 65_535
    d = np.full((2 * n, 2 * n), big, dtype=np.int64)
    np.fill_diagonal(d, 0)
    for i in range(n):
        d[i, n + i] = d[n + i, i] = 0
        for j in range(n):
            if i != j:
                # out-copy of i to in-copy of j carries c_ij
                d[n + i, j] = d[j, n + i] = s[i, j] + m
    tour = fast_tsp.find_tour(d.tolist(), duration_seconds=budget)
    # Walk the tour in the direction where i is followed by its out-copy n+i.
    k = tour.index(0)
    t = tour[k:] + tour[:k]
    if t[1] != n:
        t = [t[0]] + t[1:][::-1]
    return [x for x in t if x < n]


def solve_ortools(w, budget, seed):
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    n = w.shape[0]
    iw = scaled(w, 1_000_000)
    mgr = pywrapcp.RoutingIndexManager(n, 1, 0)
    routing = pywrapcp.RoutingModel(mgr)
    cb = routing.RegisterTransitCallback(lambda a, b: int(iw[mgr.IndexToNode(a), mgr.IndexToNode(b)]))
    routing.SetArcCostEvaluatorOfAllVehicles(cb)
    p = pywrapcp.DefaultRoutingSearchParameters()
    p.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    p.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    p.time_limit.FromMilliseconds(int(budget * 1000))
    sol = routing.SolveWithParameters(p)
    if sol is None:
        raise RuntimeError("no solution")
    idx = routing.Start(0)
    tour = []
    while not routing.IsEnd(idx):
        tour.append(mgr.IndexToNode(idx))
        idx = sol.Value(routing.NextVar(idx))
    return tour


SOLVERS = {"lkh": solve_lkh, "fasttsp": solve_fasttsp, "ortools": solve_ortools}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--objective", default="path", choices=["path", "tour"])
    ap.add_argument("--peers", default="lkh,fasttsp,ortools")
    ap.add_argument("--budgets", default="1")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--instance", default=None)
    ap.add_argument("--header", action="store_true")
    a = ap.parse_args()
    c = read_tsplib(a.file)
    n = c.shape[0]
    w = with_dummy(c) if a.objective == "path" else c
    name = a.instance or a.file
    if a.header:
        print("instance,objective,solver,budget,seed,cost,seconds,status")
    for budget in [float(b) for b in a.budgets.split(",")]:
        for seed in [int(s) for s in a.seeds.split(",")]:
            for peer in a.peers.split(","):
                t0 = time.time()
                try:
                    tour = SOLVERS[peer](w, budget, seed)
                    order = cut_at(tour, n) if a.objective == "path" else tour
                    assert sorted(order) == list(range(n)), "not a permutation"
                    cost = order_cost(c, order, a.objective)
                    status = "ok"
                except Exception as e:  # a peer failing is a result too
                    cost, status = float("nan"), f"error: {str(e)[:60]}".replace(",", ";")
                print(f"{name},{a.objective},{peer},{budget},{seed},{cost!r},{time.time() - t0:.3f},{status}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
