"""brakesqueal.hostenv and a minimal C host that runs DiscBrake.fmu with the printed environment."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from brakesqueal.hostenv import format_environment, host_environment

C_HOST = r"""
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
typedef void* C;
typedef struct { void (*logger)(void*, const char*, int, const char*, const char*, ...);
                 void* (*alloc)(size_t, size_t); void (*free)(void*); void* step; void* env; } CB;
static void logger(void* e, const char* n, int s, const char* c, const char* fmt, ...) {
    va_list ap; va_start(ap, fmt); printf("LOG %d ", s); vprintf(fmt, ap); printf("\n"); va_end(ap); }
int main(int argc, char** argv) {
    /* argv: binary, resource URI, GUID, vr of a1 */
    void* lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { printf("DLOPEN %s\n", dlerror()); return 2; }
    C (*inst)(const char*, int, const char*, const char*, const CB*, int, int) = dlsym(lib, "fmi2Instantiate");
    int (*setup)(C, int, double, double, int, double) = dlsym(lib, "fmi2SetupExperiment");
    int (*enter)(C) = dlsym(lib, "fmi2EnterInitializationMode");
    int (*exit_)(C) = dlsym(lib, "fmi2ExitInitializationMode");
    int (*step)(C, double, double, int) = dlsym(lib, "fmi2DoStep");
    int (*getr)(C, const unsigned*, size_t, double*) = dlsym(lib, "fmi2GetReal");
    void (*fr)(C) = dlsym(lib, "fmi2FreeInstance");
    CB cb = { logger, calloc, free, NULL, NULL };
    C c = inst("chost", 1, argv[3], argv[2], &cb, 0, 0);
    if (!c) { printf("INSTANTIATE failed\n"); return 3; }
    int st = setup(c, 0, 0.0, 0.0, 0, 0.0) | enter(c) | exit_(c);
    double t = 0.0; int i;
    for (i = 0; i < 10; ++i) { st |= step(c, t, 1e-4, 1); t += 1e-4; }
    unsigned vr = (unsigned)atoi(argv[4]); double a1 = 0.0;
    st |= getr(c, &vr, 1, &a1);
    printf("STATUS %d A1 %.17g\n", st, a1);
    printf("BADSTEP %d\n", step(c, t, -1.0, 1));
    fr(c);
    return 0;
}
"""


def test_host_environment_fields():
    env = host_environment()
    assert env["version"] == f"{sys.version_info.major}.{sys.version_info.minor}"
    assert os.path.exists(env["python"])
    if env["shared"]:
        assert os.path.exists(env["libpython"])
        assert env["variables"]["LD_PRELOAD"] == env["libpython"]
    assert env["variables"]["PATH"].startswith(os.path.dirname(sys.executable))
    assert all(line.startswith("export ") for line in env["lines"])


def test_hostenv_cli():
    r = subprocess.run([sys.executable, "-m", "brakesqueal.hostenv"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "export PATH=" in r.stdout
    assert r.stdout.strip() == format_environment().strip()


@pytest.mark.skipif(shutil.which("gcc") is None or not host_environment()["shared"],
                    reason="needs gcc and a shared libpython")
def test_c_host_runs_fmu_with_printed_environment(discbrake_dir, discbrake_md, tmp_path):
    from fmpy import simulate_fmu  # noqa: F401  (fmpy only used for the reference below)

    exe = tmp_path / "chost"
    src = tmp_path / "chost.c"
    src.write_text(C_HOST)
    subprocess.run(["gcc", "-O1", "-o", str(exe), str(src), "-ldl"], check=True, capture_output=True)
    binary = str(Path(discbrake_dir) / "binaries" / "linux64" / "DiscBrake.so")
    uri = Path(discbrake_dir, "resources").as_uri()
    vr = {v.name: v.valueReference for v in discbrake_md.modelVariables}["a1"]
    args = [str(exe), binary, uri, discbrake_md.guid, str(vr)]
    base = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONPATH", "PYTHONHOME")}

    # without libpython the FMU refuses to instantiate (no crash)
    r = subprocess.run(args, capture_output=True, text=True, env=base, timeout=120)
    assert "INSTANTIATE failed" in r.stdout and "libpythonfmu-export.so" in r.stdout, r.stdout + r.stderr

    env = dict(base)
    for k, v in host_environment()["variables"].items():
        env[k] = v.replace("$PATH", base.get("PATH", ""))
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("STATUS")][0]
    status, a1 = int(line.split()[1]), float(line.split()[3])
    assert status == 0
    from brakesqueal.params import BrakeParams
    from brakesqueal.simulator import BrakeSimulator

    sim = BrakeSimulator(BrakeParams(), x0=(1e-6, 0, 0, 0))
    for _ in range(10):
        sim.step(1e-4)
    assert a1 == pytest.approx(sim.outputs()["a1"], rel=1e-12)
    assert "BADSTEP 3" in r.stdout, r.stdout
