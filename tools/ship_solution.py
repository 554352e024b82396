"""Turn an optimization's results file into a small parameters-only solution file for shipping.

    python tools/ship_solution.py runs/free.h5 reference_data/solutions/free_speed.h5 [more SRC DST pairs]
    python tools/ship_solution.py --rescore FILE.h5 [FILE.h5 ...]   # after an objective's definition changed

Keeps the root attributes (scenario, seed, version, reward, provenance), the solution and the
optimization history; drops the time series (``gaitsim replay`` brings them back bit for bit).
The reward stored is that of a fresh replay with the current model, which is what tests compare.
Writes the scenario beside it (``DST`` with ``.toml``) and, for a file in ``reference_data/solutions/``,
records the replay in ``tests/data/shipped_replays.json`` (SHA-256, sampled states, event counts: what the
replay test compares); a candidate (``reference_data/candidates/``) is written the same way, not recorded.
Paths the results name inside this repository (the scenario's start, provenance ``start``, ``seeded_from``)
are stored relative to it, as ``reference_data/...``: a batch stores the absolute paths of its machine.
``--rescore`` stores a fresh replay's reward in shipped files in place (everything else kept, the reason in
provenance ``rescored``), for when a measure's definition was corrected but the walk is unchanged.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

from gaitsim.analysis.walk_check import assess_walk
from gaitsim.results import read_results, write_results
from gaitsim.simulation.replay import replay


def _in_repo(path: object) -> object:
    """An absolute path inside this repository as a repository-relative one; anything else as it is."""
    if not isinstance(path, str) or not Path(path).is_absolute():
        return path
    try:
        return Path(path).resolve().relative_to(ROOT).as_posix()
    except ValueError:
        return path


def main(src: str, dst: str) -> None:
    res = read_results(src)
    again = replay(src)
    scenario = res.scenario
    start = _in_repo(scenario.optimizer.start)
    if start != scenario.optimizer.start:
        res = dataclasses.replace(res, scenario_toml=scenario.replace(optimizer={"start": start}).to_toml())
    shipped = dataclasses.replace(
        res,
        trajectory=None,
        events={},
        reward=again.reward,
        fell=again.fell,
        fall_reason=again.fall_reason,
        duration=again.duration,
        provenance={
            **{k: _in_repo(v) if k in ("start", "seeded_from") else v for k, v in res.provenance.items()},
            "model_sha256": again.provenance["model_sha256"],
            "source": Path(src).name,
        },
    )
    write_results(dst, shipped)
    Path(dst).with_suffix(".toml").write_text(res.scenario_toml, encoding="utf-8")
    if Path(dst).resolve().parent == ROOT / "reference_data" / "solutions":  # what the replay test holds
        _record_hash(Path(dst).name, replay(dst))
    a = assess_walk(again)
    print(f"wrote {dst}: reward {again.reward['total']:.3f}, {a.verdict}, {a.speed:.3f} m/s")


def rescore(path: str, reason: str) -> None:
    res = read_results(path)
    again = replay(path)
    if again.fell != res.fell or again.duration != res.duration:
        sys.exit(
            f"{path}: the replay walks differently ({again.duration} s, fell {again.fell}); ship it anew"
        )
    if again.reward == res.reward:
        return
    provenance = {**res.provenance, "rescored": reason}
    write_results(path, dataclasses.replace(res, reward=again.reward, provenance=provenance))
    print(f"{path}: reward {res.reward['total']:.3f} -> {again.reward['total']:.3f}")


def _record_hash(name: str, res) -> None:
    sys.path.insert(0, str(ROOT / "tests"))
    from test_shipped_solutions import replay_fingerprint  # the one definition the test compares with

    table = json.loads(HASHES.read_text())
    table[name] = replay_fingerprint(res)
    HASHES.write_text(json.dumps(dict(sorted(table.items())), indent=2) + "\n")


ROOT = Path(__file__).resolve().parents[1]
HASHES = ROOT / "tests" / "data" / "shipped_replays.json"
#: why the last --rescore was needed (kept in each rescored file's provenance)
RESCORE_REASON = "2026-12-17: measures objective debounced (a swing foot's scuff is no longer a stance)"

if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--rescore"]:
        for path in args[1:]:
            rescore(path, RESCORE_REASON)
        sys.exit(0)
    if not args or len(args) % 2:
        sys.exit("usage: ship_solution.py SRC DST [SRC DST ...]")
    for src, dst in zip(args[::2], args[1::2], strict=True):
        main(src, dst)
