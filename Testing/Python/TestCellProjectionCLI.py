# SPDX-License-Identifier: BSD-3-Clause
"""The CLI as a user runs it: every error gives a non-zero exit code and one
line saying why (bad size, non-finite transfer-function values, an output
that cannot be written, nothing drawn where the data should show); a good
run exits 0 and writes its PNG.

Run: PYTHONPATH=<build>/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 \
     TestCellProjectionCLI.py OUTDIR
"""
import subprocess
import sys
from pathlib import Path

CLI = Path(__file__).resolve().parents[2] / "apps" / "cellproj_render.py"


def run(args):
    p = subprocess.run([sys.executable, str(CLI), "--size", "64x64"] + args,
                       capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else ".") / "cli-test"
    out.mkdir(parents=True, exist_ok=True)
    (out / "a-file").write_text("not a folder")
    # (arguments, expected exit code, text the error line must hold)
    cases = [
        (["--size", "0x0"], 2, "width and height must be 1 to"),
        (["--size=-5x100"], 2, "width and height must be 1 to"),
        (["--size", "100000x100000"], 2, "width and height must be 1 to"),
        (["--opacity", "0:nan,200:1"], 1, "non-finite value"),
        (["--opacity", "inf:0,200:1"], 1, "non-finite value"),
        (["--unit-distance", "nan"], 2, "positive finite number"),
        (["-o", str(out / "a-file" / "x.png")], 1, "is not a folder"),
        (["-o", str(out)], 1, "it is a directory"),
        (["--zoom", "1e-9", "-o", str(out / "tiny.png")], 1, "nothing was drawn"),
        (["--clip", "0,0,0,1"], 2, "non-zero normal"),
        (["--clip", "1,0"], 2, "expected nx,ny,nz,d"),
        # A plane that keeps nothing: an empty image, said, and no error.
        (["--clip", "1,0,0,1e6", "-o", str(out / "empty.png")], 0, "leave nothing"),
        (["--blend", "bogus"], 2, "expected one of composite, mip"),
        (["--blend", "iso:1,nan"], 2, "with finite values"),
        (["--blend", "mip:3"], 2, "only iso takes values"),
        (["--blend", "mip", "--mapper", "raycast"], 1, "needs --mapper cellprojection"),
        (["--shade", "--mapper", "raycast"], 1, "needs --mapper cellprojection"),
        (["--shade", "sun"], 2, "invalid choice"),
        (["--shade", "--gradient", "bumpy"], 2, "invalid choice"),
        # Isovalues past the data: said, an empty image, and no error.
        (["--blend", "iso:1e9", "-o", str(out / "iso.png")], 0, "draws nothing"),
    ]
    failed = 0
    for args, rc, text in cases:
        got, _, err = run(args)
        line = [l for l in err.splitlines() if l.strip()][-1:] or [""]
        ok = got == rc and text in line[0]
        print(f"{'ok ' if ok else 'BAD'} rc {got} (want {rc}) {args}: {line[0]}")
        failed += not ok
    for extra in ([], ["--blend", "mip"], ["--blend", "iso:60,110"], ["--shade"],
                  ["--shade", "kit", "--blend", "iso:60,110"], ["--shade", "--gradient", "cell"]):
        got, stdout, err = run(extra + ["-o", str(out / "good.png")])
        ok = got == 0 and (out / "good.png").stat().st_size > 100 and "wrote" in stdout \
            and not err.strip()
        print(f"{'ok ' if ok else 'BAD'} rc {got} good render {extra}: "
              f"{stdout.strip().splitlines()[-1:]} {err.strip()}")
        failed += not ok
    print("PASSED" if not failed else f"FAILED ({failed})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
