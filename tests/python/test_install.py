"""`cmake --install build --component python` gives a package that works on its own: imported from
where it was installed, with the workers' `mapfw` binary inside it."""
import glob
import os
import subprocess
import sys
import textwrap


def test_installed_package_runs_an_embedded_job(tmp_path):
    build = os.environ["MAPFW_BUILD_DIR"]
    env = dict(os.environ, DESTDIR=str(tmp_path / "root"))
    subprocess.run(["cmake", "--install", build, "--component", "python"], check=True, env=env, capture_output=True)
    found = glob.glob(str(tmp_path / "root" / "**" / "mapfw" / "__init__.py"), recursive=True)
    assert len(found) == 1, found
    site = os.path.dirname(os.path.dirname(found[0]))
    assert os.access(os.path.join(site, "mapfw", "bin", "mapfw"), os.X_OK)
    assert not os.path.exists(os.path.join(site, "mapfw", "_build_paths.py"))  # nothing points back to the build
    child = textwrap.dedent("""
        import os, mapfw
        assert mapfw.mapfw_binary() == os.path.join(os.path.dirname(mapfw.__file__), "bin", "mapfw")
        spec = mapfw.eval_spec(mapfw.generate("random", 1, 0), [4], ["pibt"], seeds=[0, 1])
        out = mapfw.run_embedded([spec], workers=1)
        print(out["jobs"][0]["status"]["state"], len(out["jobs"][0]["rows"]))
    """)
    clean = {k: v for k, v in os.environ.items() if k not in ("MAPFW_BINARY", "PYTHONPATH")}
    clean["PYTHONPATH"] = site
    out = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, env=clean, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["DONE", "2"]
