"""One WheelRail Co-Simulation FMU instance driven through FMPy, for FMI 2.0 and FMI 3.0 alike.

The scripts in this directory use it so that each can instantiate an FMU once and reuse it with
``reset()`` across many evaluations. It hides the two differences that matter here: the FMI 2 and
FMI 3 slave classes of FMPy have different setters/getters per type (setReal/setFloat64,
getInteger/getInt32) and start the experiment differently (setupExperiment + enterInitializationMode
against enterInitializationMode(startTime)).

    with WheelRailFMU("out/WheelRail-fmi2.fmu") as fmu:
        out = fmu.evaluate({"mu": 0.5, "K_RV": 1e8})
        print(out["min_effective_damping_ratio"], out["unstable_count"])

Every value is checked against the variable's min/max from modelDescription.xml before it is set,
so a bad sweep range fails with the variable's name and allowed range rather than an FMI error.
"""
import shutil

from fmpy import extract, read_model_description

#: The outputs of the FMU (one vocabulary with the model and the CLI).
OUTPUTS = [
    "min_effective_damping_ratio",
    "max_growth_rate",
    "dominant_frequency_hz",
    "unstable_count",
    "corrugation_wavelength_m",
    "growth_index",
    "contact_force_1",
    "contact_force_2",
    "contact_force_3",
    "contact_force_4",
]

# FMPy type names (FMI 2 / FMI 3) -> kind used for dispatch.
_KIND = {
    "Real": "real",
    "Float64": "real",
    "Integer": "int",
    "Int32": "int",
    "Boolean": "bool",
}


class WheelRailFMU:
    """One instance of a WheelRail FMU (FMI 2.0 or 3.0 Co-Simulation)."""

    def __init__(self, path, instance_name="wheelrail", unzipdir=None):
        self.path = str(path)
        self.model_description = md = read_model_description(self.path)
        self.fmi_version = md.fmiVersion
        self.variables = {v.name: v for v in md.modelVariables}
        self._owns_unzipdir = unzipdir is None
        self.unzipdir = extract(self.path) if unzipdir is None else unzipdir
        common = dict(
            unzipDirectory=self.unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        if self.fmi_version.startswith("2"):
            from fmpy.fmi2 import FMU2Slave

            self.slave = FMU2Slave(guid=md.guid, **common)
        elif self.fmi_version.startswith("3"):
            from fmpy.fmi3 import FMU3Slave

            self.slave = FMU3Slave(guid=md.guid, **common)  # FMPy keeps instantiationToken in guid
        else:
            raise ValueError(f"{self.path}: unsupported fmiVersion {self.fmi_version}")
        self.slave.instantiate()
        self.time = 0.0
        self._initialized = False
        self._closed = False

    @property
    def fmi3(self):
        return self.fmi_version.startswith("3")

    def default(self, name):
        """The start value of `name` from modelDescription.xml (as float)."""
        v = self._variable(name)
        if v.start is None:
            raise ValueError(f"variable `{name}` has no start value")
        if _KIND[v.type] == "bool":
            return float(str(v.start).lower() in ("true", "1"))
        return float(v.start)

    def limits(self, name):
        """(min, max) of `name`, None where modelDescription.xml gives none."""
        v = self._variable(name)
        lo = float(v.min) if v.min is not None else None
        hi = float(v.max) if v.max is not None else None
        return lo, hi

    def _variable(self, name):
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"the FMU has no variable `{name}`") from None

    def set(self, values):
        """Sets parameters/inputs by name; numbers are range-checked first."""
        groups = {"real": ([], []), "int": ([], []), "bool": ([], [])}
        for name, value in values.items():
            v = self._variable(name)
            kind = _KIND[v.type]
            if kind != "bool":
                lo, hi = self.limits(name)
                if (lo is not None and value < lo) or (hi is not None and value > hi):
                    raise ValueError(f"`{name}` = {value} is outside its range [{lo}, {hi}]")
            refs, vals = groups[kind]
            refs.append(v.valueReference)
            vals.append(bool(value) if kind == "bool" else (int(value) if kind == "int" else float(value)))
        s = self.slave
        for kind, (refs, vals) in groups.items():
            if not refs:
                continue
            if kind == "real":
                (s.setFloat64 if self.fmi3 else s.setReal)(refs, vals)
            elif kind == "int":
                (s.setInt32 if self.fmi3 else s.setInteger)(refs, vals)
            else:
                s.setBoolean(refs, vals)

    def get(self, names=OUTPUTS):
        """Values by name (Integer as int, Boolean as bool, Real as float)."""
        s = self.slave
        out = {}
        for name in names:
            v = self._variable(name)
            kind = _KIND[v.type]
            r = [v.valueReference]
            if kind == "real":
                out[name] = float((s.getFloat64 if self.fmi3 else s.getReal)(r)[0])
            elif kind == "int":
                out[name] = int((s.getInt32 if self.fmi3 else s.getInteger)(r)[0])
            else:
                out[name] = bool(s.getBoolean(r)[0])
        return out

    def start(self, values=None, start_time=0.0):
        """Sets `values` as start values and initializes the instance at `start_time`."""
        if self._initialized:
            raise RuntimeError("start() twice without reset()")
        if self.fmi3:
            self.set(values or {})
            self.slave.enterInitializationMode(startTime=start_time)
        else:
            self.slave.setupExperiment(startTime=start_time)
            self.set(values or {})
            self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = start_time
        self._initialized = True

    def step(self, h):
        """One communication step of length `h` (s) with the inputs held at their current values."""
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def reset(self):
        """Back to the instantiated state with the start values of modelDescription.xml."""
        self.slave.reset()
        self.time = 0.0
        self._initialized = False

    def evaluate(self, values, steps=1, step_size=1e-3, outputs=OUTPUTS):
        """Start values -> initialize -> `steps` steps -> outputs, then reset for the next point."""
        try:
            self.start(values)
            for _ in range(steps):
                self.step(step_size)
            return self.get(outputs)
        finally:
            self.reset()

    def close(self):
        if self._closed:
            return
        self._closed = True
        if self._initialized:
            self.slave.terminate()
        self.slave.freeInstance()
        if self._owns_unzipdir:
            shutil.rmtree(self.unzipdir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
