"""A short FMPy co-simulation master for the speed loop: the tests' and the benchmark's driver.

It drives the two FMUs through `fmpy.fmi2.FMU2Slave` exactly as the interface prescribes:
instantiate, setupExperiment, set parameters, enter/exit initialization, then per communication
step either

* Gauss–Seidel, plant first (default): plant.doStep, read speed, set controller.measurement,
  controller.doStep, read u, set plant.iq_ref. The controller samples y(t+h), which is textbook
  sampled-data control with no extra delay; or
* Jacobi: both FMUs step with the values exchanged at the end of the previous step, which adds
  one sample of delay; the first step uses the values from initialization.

`LoopDriver.run_like_simulate_ssp` is a separate, line-by-line mirror of FMPy's own SSP master
(`fmpy.ssp.simulation.simulate_ssp`, FMPy 0.3.32), which differs from both schemes above in ways
that matter for a controller with memory; its docstring lists them.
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
            plant_in, controller_in = u, speed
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
                elif scheme == "jacobi":
                    plant.set("iq_ref", plant_in)
                    controller.set("measurement", controller_in)
                    plant.slave.doStep(t, step)
                    controller.slave.doStep(t, step)
                    speed, u = plant.get("speed"), controller.get("u")
                    plant_in, controller_in = u, speed
                else:
                    raise ValueError(f"unknown scheme {scheme!r}: gauss-seidel or jacobi")
                speeds[k + 1], outputs[k + 1] = speed, u
        finally:
            plant.close()
            controller.close()
        return LoopResult(time, speeds, outputs)

    def run_like_simulate_ssp(
        self, stop: float, step: float, reference: float = 1.0, controller_parameters=None
    ) -> LoopResult:
        """The shipped speed loop stepped exactly as `fmpy.ssp.simulation.simulate_ssp` steps it
        (FMPy 0.3.32, `simulate_ssp(ssp, stop_time=stop, step_size=step,
        input={"reference": lambda t: reference})`):

        * ParameterBindings are ignored (`parameter_set=None`): the FMUs run on their start
          values unless `controller_parameters` is given (for experiments only).
        * Every connector's value starts at 0.0, and no input is set before or during
          initialization: both FMUs initialize on their start values, so the controller's first
          sample (at t0) sees reference = measurement = 0 and u(t0) = 0.
        * Per step, in `<Elements>` order (controller, then plant): set the component's inputs
          from its connectors, doStep(time, step), read its outputs into its connectors. Only
          then are the connections applied (start value → end connector): a Jacobi scheme.
        * The system input `reference` is set from `input` at the start of each step, but it
          reaches controller.reference only through a connection, i.e. one step later: the
          controller's samples at t0 and t1 see reference 0, the first one seeing the step is t2.
        * `time` advances by repeated addition (`time += step_size`) while `time < stop_time`,
          so there may be one row more than stop/step (3001 for 0.3 s at 1e-4) and the
          communication points carry the addition's rounding; mirrored here.
        * Row k holds time t_k and the connector values after the step that starts at t_k (and
          after the connections), so row k's plant.speed is y(t_{k+1}).

        The result's `time` is the rows' times and `speed`/`u` the rows' plant.speed/controller.u.
        """
        controller = self.instance("controller")
        plant = self.instance("plant")
        try:
            for fmu in (controller, plant):
                fmu.slave.instantiate()
                fmu.slave.setupExperiment(startTime=0.0)
                if fmu is controller and controller_parameters:
                    for name, value in controller_parameters.items():
                        fmu.set(name, value)
                fmu.slave.enterInitializationMode()
                fmu.slave.exitInitializationMode()
            system_reference = 0.0
            controller_reference = controller_measurement = controller_u = 0.0
            plant_iq_ref = plant_load_torque = plant_speed = 0.0
            times, speeds, outputs = [], [], []
            time = 0.0
            while time < stop:
                system_reference = reference
                controller.set("reference", controller_reference)
                controller.set("measurement", controller_measurement)
                controller.slave.doStep(time, step)
                controller_u = controller.get("u")
                plant.set("iq_ref", plant_iq_ref)
                plant.set("load_torque", plant_load_torque)
                plant.slave.doStep(time, step)
                plant_speed = plant.get("speed")
                # The connections, after all components stepped.
                controller_measurement = plant_speed
                plant_iq_ref = controller_u
                controller_reference = system_reference
                times.append(time)
                speeds.append(plant_speed)
                outputs.append(controller_u)
                time += step
        finally:
            plant.close()
            controller.close()
        return LoopResult(np.array(times), np.array(speeds), np.array(outputs))
