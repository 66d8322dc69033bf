"""A short FMPy co-simulation master for the speed loop: the tests' and the benchmark's driver.

It drives the two FMUs through `fmpy.fmi2.FMU2Slave` exactly as the interface prescribes:
instantiate, setupExperiment, set parameters, enter/exit initialization, then per communication
step either

* Gauss–Seidel, plant first (default): plant.doStep, read speed, set controller.measurement,
  controller.doStep, read u, set plant.iq_ref. The controller samples y(t+h), which is textbook
  sampled-data control with no extra delay; or
* Jacobi: both FMUs step with the values exchanged at the end of the previous step (what
  `fmpy.ssp.simulation.simulate_ssp` does), which adds one sample of delay. "jacobi" exchanges
  the values from initialization first; "jacobi-zero" starts every exchanged value at 0, as
  `simulate_ssp` does.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Fmu:
    """One instantiated co-simulation FMU with its variables addressable by name."""

    def __init__(self, unzip_dir: str, model_description, instance_name: str, guid=None):
        self.description = model_description
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.slave = FMU2Slave(
            guid=model_description.guid if guid is None else guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def set(self, name: str, value):
        variable = self.variables[name]
        if variable.type == "Real":
            self.slave.setReal([variable.valueReference], [float(value)])
        elif variable.type == "Integer":
            self.slave.setInteger([variable.valueReference], [int(value)])
        elif variable.type == "Boolean":
            self.slave.setBoolean([variable.valueReference], [bool(value)])
        else:
            raise TypeError(f"{name}: unsupported type {variable.type}")

    def get(self, name: str):
        variable = self.variables[name]
        if variable.type == "Real":
            return self.slave.getReal([variable.valueReference])[0]
        if variable.type == "Integer":
            return self.slave.getInteger([variable.valueReference])[0]
        if variable.type == "Boolean":
            return bool(self.slave.getBoolean([variable.valueReference])[0])
        raise TypeError(f"{name}: unsupported type {variable.type}")

    def start(self, parameters: dict, inputs: dict, start_time: float = 0.0):
        """instantiate → setupExperiment → parameters → initialization mode (inputs) → step mode."""
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=start_time)
        for name, value in parameters.items():
            self.set(name, value)
        self.slave.enterInitializationMode()
        for name, value in inputs.items():
            self.set(name, value)
        self.slave.exitInitializationMode()

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


@dataclass
class LoopResult:
    """Sampled signals at the communication points t_k = k·h, k = 0…n."""

    time: np.ndarray
    speed: np.ndarray
    u: np.ndarray
    extra: dict = field(default_factory=dict)


def gains(kp, ki, lam, kd, mu) -> dict:
    """Controller parameters for manual gains (the paper prints Kp/Ki/λ/Kd/μ)."""
    return {"Kp": kp, "Ki": ki, "lambda": lam, "Kd": kd, "mu": mu}


class LoopDriver:
    """Extracts both FMUs once; each `run` instantiates fresh instances and frees them after."""

    def __init__(self, controller_fmu: Path, plant_fmu: Path):
        self.paths = {"controller": str(controller_fmu), "plant": str(plant_fmu)}
        self.descriptions = {k: read_model_description(p) for k, p in self.paths.items()}
        self.unzip_dirs = {k: extract(p) for k, p in self.paths.items()}

    def instance(self, which: str, name: str | None = None, guid=None) -> Fmu:
        return Fmu(self.unzip_dirs[which], self.descriptions[which], name or which, guid)

    def close(self):
        for directory in self.unzip_dirs.values():
            shutil.rmtree(directory, ignore_errors=True)

    def run(
        self,
        controller_parameters: dict,
        stop: float = 1.0,
        step: float = 1e-4,
        reference: float = 1.0,
        load_torque: float = 0.0,
        load_time: float | None = None,
        plant_parameters: dict | None = None,
        scheme: str = "gauss-seidel",
    ) -> LoopResult:
        """Closed loop from rest: reference step of `reference` rpm at t = 0, and optionally a
        load torque step of `load_torque` N·m at the first communication point ≥ `load_time`."""
        steps = int(round(stop / step))
        controller = self.instance("controller")
        plant = self.instance("plant")
        try:
            plant.start(plant_parameters or {}, {"iq_ref": 0.0, "load_torque": 0.0})
            speed = plant.get("speed")
            controller.start(controller_parameters, {"reference": reference, "measurement": speed})
            u = controller.get("u")
            time = np.arange(steps + 1) * step
            speeds = np.empty(steps + 1)
            outputs = np.empty(steps + 1)
            speeds[0], outputs[0] = speed, u
            # Jacobi: the values exchanged at the end of the previous step.
            plant_in, controller_in = (0.0, 0.0) if scheme == "jacobi-zero" else (u, speed)
            for k in range(steps):
                t = k * step
                if load_time is not None and t >= load_time - 1e-12:
                    plant.set("load_torque", load_torque)
                if scheme == "gauss-seidel":
                    plant.set("iq_ref", u)
                    plant.slave.doStep(t, step)
                    speed = plant.get("speed")
                    controller.set("measurement", speed)
                    controller.slave.doStep(t, step)
                    u = controller.get("u")
                elif scheme in ("jacobi", "jacobi-zero"):
                    plant.set("iq_ref", plant_in)
                    controller.set("measurement", controller_in)
                    plant.slave.doStep(t, step)
                    controller.slave.doStep(t, step)
                    speed, u = plant.get("speed"), controller.get("u")
                    plant_in, controller_in = u, speed
                else:
                    raise ValueError(f"unknown scheme {scheme!r}: gauss-seidel, jacobi or jacobi-zero")
                speeds[k + 1], outputs[k + 1] = speed, u
        finally:
            plant.close()
            controller.close()
        return LoopResult(time, speeds, outputs)
