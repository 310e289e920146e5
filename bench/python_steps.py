"""Environment steps per second from Python: sacrwb's simulator vs Python + TraCI + SUMO.

One step is one 1 s decision step of one world, with a fixed action and no learning:

- ParallelEnv: the PettingZoo-style environment, action 0.5 for every agent.
- VectorEnv: n worlds stepped in C++ per call (threads 1 and 2); a call counts n steps.
- TraCI+SUMO: the same scenario (net, routes and the seed's arrivals from
  sacrwb.write_sumo_scenario) in SUMO driven by a plain TraCI loop: per decision step,
  round(1 / dt) simulation steps, one observation built from subscription data and one
  command (setAcceleration) per vehicle in the control zone, at SUMO step lengths of 0.1 s
  and 1 s. Each vehicle is subscribed and given its speed mode once, when it departs.

Only the stepping loops are timed (no construction, no SUMO start-up). Run from the
repository root after building the Python module:

    PYTHONPATH=build/python /usr/bin/python3 bench/python_steps.py [--demand high] [--json out.json]

--skip-traci leaves out the SUMO rows on machines without sumo.
"""

import argparse
import contextlib
import io
import json
import os
import tempfile
import time

import numpy as np

import sacrwb

CONTROL_DISTANCE_M = 30.0  # the scenario's control zone: the last 30 m before the stop line
ACTION = 0.5               # the fixed action of every loop
ACC_MAX_MPS2 = 3.0         # the built-in maps action a to 3 a m/s^2
DECISION_S = 1.0           # decision interval
APPROACHES = ("N_in", "E_in", "S_in", "W_in")
# SUMO speed mode of the project's SUMO backend (docs/sumo.md): SUMO's right of way for
# approaching foes off (in the built-in world the controller decides who enters), its safe
# speed behind the leader and its in-junction yielding kept. With SUMO's default (31) its
# priority junction queues the approaches: about 8 vehicles in the zone per step and 30 of
# 335 never inserted at medium demand, against about 1 in the built-in world.
SPEED_MODE = 23


def overrides_for(demand, episode_steps):
    return [f"demand.profile={demand}", f"episode.steps={episode_steps}"]


def bench_parallel(overrides, episode_steps, seconds):
    env = sacrwb.ParallelEnv(config=None, overrides=overrides, seed=1)
    env.reset(seed=1)
    # Warm-up: one whole episode (the first one pays a one-off stall of ~0.15 s).
    while env.steps < episode_steps:
        env.step({a: ACTION for a in env.agents})
    env.reset()
    steps = agents = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        # env.agents may also be empty mid-episode; the episode is over after its last step.
        if env.steps >= episode_steps:
            env.reset()
        actions = {a: ACTION for a in env.agents}
        agents += len(actions)
        env.step(actions)
        steps += 1
    elapsed = time.perf_counter() - t0
    return dict(steps=steps, seconds=elapsed, agents_per_step=agents / steps)


def bench_vector(overrides, n, threads, seconds):
    vec = sacrwb.VectorEnv(n, config=None, overrides=overrides, seed=1,
                           threads=threads)
    _, info = vec.reset()
    actions = np.full((n, vec.max_agents), ACTION, dtype=np.float32)  # allocated once
    for _ in range(50):  # warm-up: first allocations, thread start
        _, _, _, _, info = vec.step(actions)
    calls = agents = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        agents += int(info["mask"].sum())  # the slots that act in this call
        _, _, _, _, info = vec.step(actions)
        calls += 1
    elapsed = time.perf_counter() - t0
    return dict(steps=calls * n, seconds=elapsed, agents_per_step=agents / (calls * n))


def bench_traci(scenario_dir, dt, decision_steps):
    import traci
    import traci.constants as tc

    net = os.path.join(scenario_dir, "net.net.xml")
    routes = os.path.join(scenario_dir, "routes.rou.xml")
    vehicles = os.path.join(scenario_dir, "vehicles.rou.xml")
    # Options beyond the scenario only make SUMO quiet and skip work: no step log, no
    # warnings, no XML schema validation of the inputs (without SUMO_HOME it would look the
    # schemas up on the web). Insertion, teleporting (300 s) and collisions stay SUMO's
    # defaults.
    cmd = ["sumo", "-n", net, "-r", routes + "," + vehicles,
           "--step-length", str(dt), "--seed", "1",
           "--no-step-log", "true", "--no-warnings", "true",
           "--xml-validation", "never", "--xml-validation.net", "never"]
    t_start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):  # traci's "Retrying" while SUMO starts
        traci.start(cmd)
    startup_s = time.perf_counter() - t_start
    try:
        vmax = traci.vehicletype.getMaxSpeed("sacrwb_idm")
        # Static: lane -> (approach index, length) for the approach lanes only.
        lanes = {}
        for lane in traci.lane.getIDList():
            edge = traci.lane.getEdgeID(lane)
            if edge in APPROACHES:
                lanes[lane] = (APPROACHES.index(edge), traci.lane.getLength(lane))
        # Departures arrive with every step's answer (no extra round trip to ask).
        traci.simulation.subscribe([tc.VAR_DEPARTED_VEHICLES_IDS])
        vehicle_vars = [tc.VAR_LANE_ID, tc.VAR_LANEPOSITION, tc.VAR_SPEED]
        # setAcceleration holds the action's acceleration for the decision interval, the
        # meaning the built-in gives an action (setSpeed would set a target speed that stays
        # until released); SUMO still caps it by its safe speed and the speed limit.
        acc = ACTION * ACC_MAX_MPS2  # the fixed policy's output for every observation
        substeps = round(DECISION_S / dt)
        inv_zone, inv_v = 1.0 / CONTROL_DISTANCE_M, 1.0 / vmax

        controlled = departed = 0
        t0 = time.perf_counter()
        for _ in range(decision_steps):
            for _ in range(substeps):
                traci.simulationStep()
                new = traci.simulation.getSubscriptionResults()[tc.VAR_DEPARTED_VEHICLES_IDS]
                for vid in new:  # once per vehicle, not per step
                    traci.vehicle.subscribe(vid, vehicle_vars)
                    traci.vehicle.setSpeedMode(vid, SPEED_MODE)
                departed += len(new)
            # Vehicles in the control zone and, per approach, the one nearest its line.
            zone = []
            nearest = [None] * len(APPROACHES)
            for vid, r in traci.vehicle.getAllSubscriptionResults().items():
                info = lanes.get(r[tc.VAR_LANE_ID])
                if info is None:
                    continue
                d = info[1] - r[tc.VAR_LANEPOSITION]
                if d > CONTROL_DISTANCE_M:
                    continue
                v = r[tc.VAR_SPEED]
                zone.append((vid, info[0], d, v))
                k = info[0]
                if nearest[k] is None or d < nearest[k][0]:
                    nearest[k] = (d, v)
            obs = {}
            for vid, k, d, v in zone:
                # Own distance and speed, then for each other approach: present, its nearest
                # vehicle's distance and speed (the spirit of the built-in's observation).
                feats = [d * inv_zone, v * inv_v]
                for j in range(1, len(APPROACHES)):
                    other = nearest[(k + j) % len(APPROACHES)]
                    if other is None:
                        feats += (0.0, 1.0, 0.0)
                    else:
                        feats += (1.0, other[0] * inv_zone, other[1] * inv_v)
                obs[vid] = np.array(feats, dtype=np.float32)
            for vid in obs:
                traci.vehicle.setAcceleration(vid, acc, DECISION_S)
            controlled += len(zone)
        elapsed = time.perf_counter() - t0
        extra = dict(startup_s=startup_s,
                     departed=departed,
                     pending=len(traci.simulation.getPendingVehicles()),
                     sim_time_s=traci.simulation.getTime())
    finally:
        traci.close()
    return dict(steps=decision_steps, seconds=elapsed,
                agents_per_step=controlled / decision_steps, **extra)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--demand", choices=("low", "medium", "high"), default="medium")
    p.add_argument("--steps", type=int, default=1000,
                   help="decision steps of each TraCI loop, and episode length of all loops")
    p.add_argument("--n", type=int, default=16, help="worlds of the VectorEnv rows")
    p.add_argument("--seconds", type=float, default=2.5,
                   help="time budget of each built-in loop")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    p.add_argument("--skip-traci", action="store_true", help="leave out the SUMO rows")
    args = p.parse_args()
    overrides = overrides_for(args.demand, args.steps)
    if not args.skip_traci:
        import importlib.util
        if importlib.util.find_spec("traci") is None:  # SUMO's client, Debian's sumo-tools
            p.error("SUMO's traci module is missing: bash scripts/setup.sh python installs it "
                    "(or pass --skip-traci)")

    rows = {}
    rows["ParallelEnv"] = bench_parallel(overrides, args.steps, args.seconds)
    for threads in (1, 2):
        rows[f"VectorEnv n={args.n} threads={threads}"] = bench_vector(
            overrides, args.n, threads, args.seconds)
    traci_rows = []
    if not args.skip_traci:
        with tempfile.TemporaryDirectory() as d:
            vehicles = sacrwb.write_sumo_scenario(d, config=None, overrides=overrides, seed=1,
                                                  horizon_s=args.steps * DECISION_S)
            for dt, label in ((0.1, "0.1 s"), (1.0, "1 s")):
                name = f"TraCI+SUMO dt={label}"
                rows[name] = bench_traci(d, dt, args.steps)
                rows[name]["scenario_vehicles"] = vehicles
                traci_rows.append((name, label))
    for r in rows.values():
        r["steps_per_s"] = r["steps"] / r["seconds"]

    header = f"{'loop':<28}{'steps/s':>12}{'agents/step':>13}"
    header += "".join(f"{'x TraCI ' + label:>15}" for _, label in traci_rows)
    print(f"demand {args.demand}, fixed action {ACTION}")
    print(header)
    print("-" * len(header))
    for name, r in rows.items():
        line = f"{name:<28}{r['steps_per_s']:>12,.0f}{r['agents_per_step']:>13.2f}"
        for t, _ in traci_rows:
            line += f"{r['steps_per_s'] / rows[t]['steps_per_s']:>15.1f}"
        print(line)
    for t, _ in traci_rows:
        r = rows[t]
        print(f"{t}: {r['departed']} of {r['scenario_vehicles']} vehicles departed, "
              f"{r['pending']} waiting to be inserted at {r['sim_time_s']:.0f} s, "
              f"start-up {r['startup_s']:.2f} s (not timed)")

    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(demand=args.demand, n=args.n, action=ACTION, rows=rows), f, indent=2)


if __name__ == "__main__":
    main()
