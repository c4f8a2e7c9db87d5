# SPDX-License-Identifier: BSD-3-Clause
"""After a state change (new colour map; new array with its own colour map)
the Cell Projection Volume re-renders: the image changes and matches the
Bunyk ray-cast baseline of the new state."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cpv_common as cp  # noqa: E402


def main():
    args, view, rep = cp.start(globals())
    failures = []
    checks = 0

    previous = None
    for state in ("rtdata", "rtdata_warm", "dist"):
        cp.apply_state(rep, view, state)
        png = cp.render_to(view, os.path.join(args.output, "cp_%s_state.png" % state))
        checks += 1
        cp.compare(png, os.path.join(args.baselines, "cp_%s.png" % state),
                   args.threshold, failures)
        if previous is not None:
            checks += 1
            err, _ = cp.image_error(png, previous)
            print("change %s -> %s: image error %.4f" % (
                os.path.basename(previous), os.path.basename(png), err))
            if err <= args.threshold:
                failures.append("image did not change after switching to %s" % state)
        previous = png
    cp.finish(failures, checks)


main()
