#!/usr/bin/env python3
"""The force-per-finger figure of `vtpipe plot` (forces.png, docs/plot.md) from a
recording, with matplotlib:

    PYTHONPATH=python python3 examples/python/plot_forces.py runs/seed_grasp_vision_touch.vtlog forces.png

Finger forces from the best source present: PlantTruth's contacts[i].normal_force_n,
else each ContactSet stream's total force, else GripperCommand's finger_force_n; the
desired force (GripperCommand's desired_force_n) dashed; the supervisor's phases
(PhaseEvent) as shaded bands. Time is seconds since the log's first record.
"""

import argparse

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

import vtpipe


def of_type(log, short):
    return [s.name for s in log.streams if s.type.endswith("." + short) and s.count]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("out", nargs="?", default="forces.png")
    args = ap.parse_args()

    log = vtpipe.Log(args.log)
    t0 = log.stamps().min()
    secs = lambda stream: (log.stamps(stream) - t0) * 1e-9  # noqa: E731

    fig, ax = plt.subplots(figsize=(9.6, 5.4), dpi=100)
    if of_type(log, "PlantTruth"):
        source = "PlantTruth contact normal force"
        for s in of_type(log, "PlantTruth"):
            force = log.to_numpy(s, "contacts.normal_force_n")
            for i, finger in enumerate(("left finger", "right finger")[:force.shape[1]]):
                ax.plot(secs(s), force[:, i], label=f"{finger} ({s})")
    elif of_type(log, "ContactSet"):
        source = "total force of each ContactSet"
        for s in of_type(log, "ContactSet"):
            total = np.nansum(log.to_numpy(s, "contacts.force_n"), axis=1)
            ax.plot(secs(s), total, label=f"{s} total")
    elif of_type(log, "GripperCommand"):
        source = "GripperCommand finger forces"
        for s in of_type(log, "GripperCommand"):
            force = log.to_numpy(s, "finger_force_n")
            for i in range(force.shape[1]):
                ax.plot(secs(s), force[:, i], label=f"finger {i + 1} ({s})")
    else:
        raise SystemExit(f"{args.log}: no PlantTruth, ContactSet or GripperCommand stream")
    for s in of_type(log, "GripperCommand"):
        ax.plot(secs(s), log.to_numpy(s, "desired_force_n"), "--", color="black",
                label=f"desired ({s}) force")

    # Phase bands: from each PhaseEvent to the next (the last to the end of the log).
    end = (log.stamps().max() - t0) * 1e-9
    colours = matplotlib.colormaps["Pastel1"].colors
    for s in of_type(log, "PhaseEvent")[:1]:
        events = log.to_frame(s)
        starts = list(secs(s))
        for k, (start, phase) in enumerate(zip(starts, events["to"])):
            stop = starts[k + 1] if k + 1 < len(starts) else end
            ax.axvspan(start, stop, color=colours[k % len(colours)], alpha=0.5, lw=0)
            ax.text(start, 1.0, " " + str(phase).removeprefix("FUSION_PHASE_").lower(),
                    transform=ax.get_xaxis_transform(), va="top", fontsize=8)

    fig.suptitle("Normal force per finger")
    ax.set_title(f"source: {source}", fontsize=10)
    ax.set_xlabel("time since the first record [s]")
    ax.set_ylabel("normal force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
