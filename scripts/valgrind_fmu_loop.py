"""The FMPy loop scripts/valgrind_check.sh runs under valgrind: both FMUs instantiated, stepped
in closed loop (fixed and irregular steps), FMU states got, serialized, read back, set and freed,
a refused call, then terminated, freed and their libraries unloaded, twice (a reload must not
leak either). Usage: valgrind_fmu_loop.py CONTROLLER.fmu PLANT.fmu STEPS"""

import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


def slave(path, name):
    description = read_model_description(path)
    directory = extract(path)
    s = FMU2Slave(guid=description.guid, unzipDirectory=directory,
                  modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
    names = {v.name: v.valueReference for v in description.modelVariables}
    return s, names, directory


def run(controller_fmu, plant_fmu, steps):
    ctl, cv, cdir = slave(controller_fmu, "controller")
    plant, pv, pdir = slave(plant_fmu, "plant")
    for s in (ctl, plant):
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    ctl.setReal([cv["reference"]], [1000.0])
    for s in (ctl, plant):
        s.exitInitializationMode()
    t, u = 0.0, ctl.getReal([cv["u"]])[0]
    hs = [1e-4] * steps + [2.5e-4, 3.7e-5, 1.5e-4] * 10
    for k, h in enumerate(hs):
        plant.setReal([pv["iq_ref"]], [u])
        plant.doStep(t, h)
        ctl.setReal([cv["measurement"]], plant.getReal([pv["speed"]]))
        ctl.doStep(t, h)
        u = ctl.getReal([cv["u"]])[0]
        t += h
        if k == steps // 2:
            for s in (ctl, plant):
                state = s.getFMUstate()
                data = s.serializeFMUstate(state)
                again = s.deSerializeFMUstate(data)
                s.setFMUstate(again)
                s.freeFMUstate(again)
                s.freeFMUstate(state)
    # A refused call (logged, status only) must not leak either.
    try:
        ctl.doStep(t + 1.0, 1e-4)
        raise AssertionError("a doStep that does not continue the last one was accepted")
    except Exception as refused:
        assert "fmi2DoStep" in str(refused) or "status" in str(refused).lower(), refused
    for s in (ctl, plant):
        try:
            s.terminate()
        except Exception:
            pass
        s.freeInstance()
        s.freeLibrary()
    shutil.rmtree(cdir, ignore_errors=True)
    shutil.rmtree(pdir, ignore_errors=True)
    return t


if __name__ == "__main__":
    controller_fmu, plant_fmu, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
    for _ in range(2):
        run(controller_fmu, plant_fmu, steps)
    print("valgrind_fmu_loop: done")
