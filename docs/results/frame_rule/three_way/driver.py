"""Run chosen bench units (ktdsl.bench.trials.run_job) in a pool; each result to its own JSON as it completes."""
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ktdsl.bench.trials import Job, run_job

out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)
workers = int(sys.argv[2])
plan = []
for spec in sys.argv[3:]:  # unit:trial:exp,exp
    unit, trial, exps = spec.split(":")
    plan.append(Job(int(trial), unit, 0, frozenset(exps.split(","))))

def work(job):
    start = time.time()
    result = run_job(job)
    return job, result, time.time() - start

with ProcessPoolExecutor(max_workers=workers) as pool:
    futures = [pool.submit(work, job) for job in plan]
    for future in as_completed(futures):
        job, result, wall = future.result()
        name = f"{job.unit}_{job.trial}.json"
        (out / name).write_text(json.dumps({"trial": job.trial, "unit": job.unit, "wall_s": wall, "result": result}, indent=1))
        print(time.strftime("%H:%M:%S"), name, f"{wall:.0f} s wall", flush=True)
