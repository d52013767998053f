"""Where a finished CrossQ run's learning curve goes past its budget: resume the run's last
checkpoint in a scratch folder (the run itself is never touched) and train on, evaluating the
deterministic policy on the run's own evaluation seeds every `--every` steps, as the run did.

The question it answers (issue 44): would more env steps of the same learner lift halfcheetah's
expert data to 80% of D4RL's (a return of ~8,460), e.g. the ~430k steps that sbx's faster CrossQ
would fit in the wall time of sb3-contrib's 300k (bench/learner_rate.py)? The resume is exact
(the run's resume.pkl), and the replay buffer is copied into one sized to the new budget, so
nothing is overwritten: up to the run's last step it is the run, past it an unbroken longer run.

Run: `python bench/learner_extend.py runs/sac/crossq-halfcheetah-cpu-s0 --to 440000 --csv OUT`
(one thread). Prints a Markdown table of steps, return and wall seconds; `--csv` writes it. It
resumes its own scratch folder (`--scratch`) after a kill; run again once finished, it only
evaluates the final policy (the run's `final_episodes`) and writes the table. Not a test.
"""

from __future__ import annotations

import argparse
import csv
import os
import pickle
import shutil
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from hdbench.families.locomotion import sac  # noqa: E402
from hdbench.families.locomotion.envs import D4RL_REFS  # noqa: E402
from hdbench.families.locomotion.sac_state import restore  # noqa: E402


def _grow_buffer(model, size: int) -> None:
    """Give `model` a replay buffer of `size` holding the old one's transitions in order."""
    old = model.replay_buffer
    held = old.buffer_size if old.full else old.pos
    new = type(old)(size, old.observation_space, old.action_space, device="cpu", n_envs=1)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        getattr(new, name)[:held] = getattr(old, name)[:held]
    new.pos, new.full = held, False
    model.replay_buffer = new


def _load(scratch: Path, config: dict, to: int):
    """(model, rows) from the scratch folder's own checkpoint, else from the run's."""
    from sb3_contrib import CrossQ

    ckpt = scratch / "ckpt"
    env = sac._make_env(config["env"])
    model = CrossQ.load(ckpt / "model.zip", env=env, device="cpu")
    model.load_replay_buffer(ckpt / "replay.pkl")
    with open(ckpt / "resume.pkl", "rb") as f:
        restore(model, pickle.load(f))
    if model.replay_buffer.buffer_size < to:
        _grow_buffer(model, to)
    rows = []
    if (scratch / "curve.csv").exists():
        with open(scratch / "curve.csv") as f:
            rows = [r for r in csv.DictReader(f) if int(r["steps"]) <= model.num_timesteps]
    return model, rows


def _save(scratch: Path, model, rows: list[dict]) -> None:
    sac.write_checkpoint_folder(model, scratch / "ckpt", scratch / ".ckpt.tmp")
    with open(scratch / "curve.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["steps", "mean_return", "std_return", "wall_seconds"])
        w.writeheader()
        w.writerows(rows)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, help="a finished CrossQ run folder (runs/sac/...)")
    p.add_argument("--to", type=int, required=True, help="train until this many env steps")
    p.add_argument("--every", type=int, default=10_000, help="evaluate every N steps")
    p.add_argument("--scratch", type=Path, default=None, help="default: <run>-extend")
    p.add_argument("--csv", type=Path, default=None)
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    config = sac.read_json(a.run / "config.json")
    if config.get("learner") != "crossq":
        raise SystemExit(f"{a.run}: not a CrossQ run (config.json learner)")
    state = sac.read_json(a.run / "state.json")
    scratch = a.scratch or a.run.with_name(a.run.name + "-extend")
    scratch.mkdir(parents=True, exist_ok=True)
    if not (scratch / "ckpt").exists():
        shutil.copytree(a.run / state["checkpoint"], scratch / "ckpt")
    model, rows = _load(scratch, config, a.to)
    seeds = sac.eval_seeds(config["seed"], config["eval_episodes"])
    wall = float(rows[-1]["wall_seconds"]) if rows else 0.0
    while model.num_timesteps < a.to:
        chunk = min(a.every - model.num_timesteps % a.every, a.to - model.num_timesteps)
        t0 = time.perf_counter()
        model.learn(chunk, reset_num_timesteps=False)
        dt = time.perf_counter() - t0
        wall += dt
        ret = sac.evaluate(config["env"], sac._actor(model).act, seeds)
        rows.append(
            {
                "steps": model.num_timesteps,
                "mean_return": round(float(ret.mean()), 2),
                "std_return": round(float(ret.std()), 2),
                "wall_seconds": round(wall, 1),
            }
        )
        _save(scratch, model, rows)
        print(
            f"{model.num_timesteps} steps: return {ret.mean():.0f} ± {ret.std():.0f}, "
            f"{chunk / dt:.1f} steps/s",
            flush=True,
        )
    final = sac.evaluate(
        config["env"],
        sac._actor(model).act,
        sac.eval_seeds(config["seed"], config["final_episodes"]),
    )
    lo, hi = D4RL_REFS[config["env"]]
    rows = [{**r, "kind": "curve", "episodes": len(seeds)} for r in rows] + [
        {
            "steps": model.num_timesteps,
            "mean_return": round(float(final.mean()), 2),
            "std_return": round(float(final.std()), 2),
            "wall_seconds": rows[-1]["wall_seconds"] if rows else 0.0,
            "kind": "final",
            "episodes": len(final),
        }
    ]
    for r in rows:
        r["score_d4rl"] = round(100 * (float(r["mean_return"]) - lo) / (hi - lo), 2)
    print("\n| steps | evaluation | episodes | return | D4RL's scale | wall s (extension) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['steps']} | {r['kind']} | {r['episodes']} | {float(r['mean_return']):.0f} "
            f"| {r['score_d4rl']:.1f} | {r['wall_seconds']} |"
        )
    if a.csv:
        a.csv.parent.mkdir(parents=True, exist_ok=True)
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
