# SPDX-License-Identifier: BSD-3-Clause
"""The Python package as a user installs it: pip install . in a virtual
environment made with --system-site-packages (so that it sees the system's
VTK, as the package is built against it), then

1. the console script cellproj-render renders the bundled brain;
2. the mapper imports and renders from the installed package;
3. the package refuses, with an ImportError naming both versions, to load
   into a VTK other than the one it was built for (a stand-in vtkmodules
   that reports another version), and says what is missing when there is
   no VTK at all.

Usage: TestCellProjectionPackage.py SOURCE_DIR WORK_DIR
scikit-build-core comes from the system (Debian 13, sid) or, where Debian has
none (Debian 12), from PyPI into the environment.
"""
import os
import shutil
import subprocess
import sys
import textwrap
import venv
from pathlib import Path


def run(cmd, **kw):
    print("$", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], text=True, capture_output=True, **kw)


def main():
    source, work = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    env_dir = work / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    if run([py, "-c", "import scikit_build_core"]).returncode != 0:
        r = run([py, "-m", "pip", "install", "-q", "scikit-build-core>=0.10"])
        if r.returncode != 0:
            print(f"FAILED: scikit-build-core is neither installed nor on PyPI here:\n{r.stderr}")
            return 1
    r = run([py, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
             f"--config-settings=build-dir={work / 'build'}", source])
    print(r.stdout[-2000:], r.stderr[-4000:])
    if r.returncode != 0:
        print("FAILED: pip install .")
        return 1
    ok = True

    out = work / "brain.png"
    r = run([env_dir / "bin" / "cellproj-render", "--size", "160x160", "-o", out],
            cwd=work)
    print(r.stdout, r.stderr[-2000:])
    good = r.returncode == 0 and out.is_file() and "wrote" in r.stdout
    print(f"{'ok ' if good else 'BAD'} cellproj-render (the console script)")
    ok &= good

    probe = textwrap.dedent("""
        import cellprojection
        from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper
        m = vtkCellProjectionMapper()
        print(cellprojection.__file__, cellprojection.built_for_vtk, m.GetClassName())
    """)
    r = run([py, "-c", probe], cwd=work)
    print(r.stdout, r.stderr[-2000:])
    good = r.returncode == 0 and str(env_dir) in r.stdout and "vtkCellProjectionMapper" in r.stdout
    print(f"{'ok ' if good else 'BAD'} imported from the environment")
    ok &= good
    built_for = r.stdout.split()[1] if good else "?"

    # Another VTK: a stand-in vtkmodules first on the path.
    other = work / "other-vtk" / "vtkmodules"
    other.mkdir(parents=True)
    (other / "__init__.py").write_text("")
    (other / "vtkCommonCore.py").write_text(
        "class vtkVersion:\n    @staticmethod\n    def GetVTKVersion():\n        return '9.9.9'\n")
    none = work / "no-vtk" / "vtkmodules"
    none.mkdir(parents=True)
    (none / "__init__.py").write_text("")
    for name, path, expect in (("another VTK", other.parent, ["9.9.9", f"built for VTK {built_for}"]),
                               ("no VTK", none.parent, ["cannot be imported", built_for])):
        r = run([py, "-c", "import cellprojection"], cwd=work,
                env=dict(os.environ, PYTHONPATH=str(path)))
        last = (r.stderr.strip().splitlines() or [""])[-1]
        good = r.returncode != 0 and last.startswith("ImportError") and all(e in last for e in expect)
        print(f"{'ok ' if good else 'BAD'} {name}: {last}")
        ok &= good

    print("PASSED" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
