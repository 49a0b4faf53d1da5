use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice};

use super::config::to_config;
use crate::BindResult;
use encoder_ctrl::simulation::{Simulation, StepRecord, STEP_COLUMNS};

/// How a record field prints in `StepRecord.__repr__`.
trait ReprValue {
    fn repr(&self) -> String;
}
impl ReprValue for f64 {
    fn repr(&self) -> String {
        format!("{self:?}")
    }
}
impl ReprValue for i64 {
    fn repr(&self) -> String {
        self.to_string()
    }
}
impl ReprValue for bool {
    fn repr(&self) -> String {
        if *self { "True" } else { "False" }.to_string()
    }
}

/// The Python `StepRecord` from the core's one list of step columns.
macro_rules! py_step_record {
    ($( $(#[doc = $doc:literal])* $name:ident : $ty:ty ),* $(,)?) => {
        /// What one control step saw and did (SPEC section 6 timing).
        #[pyclass(name = "StepRecord", module = "encoder_ctrl._core", frozen, get_all)]
        pub struct PyStepRecord {
            $( $(#[doc = $doc])* $name: $ty, )*
        }

        impl From<StepRecord> for PyStepRecord {
            fn from(r: StepRecord) -> Self {
                PyStepRecord { $( $name: r.$name, )* }
            }
        }

        #[pymethods]
        impl PyStepRecord {
            fn __repr__(&self) -> String {
                let fields = [$( format!("{}={}", stringify!($name), self.$name.repr()) ),*];
                format!("StepRecord({})", fields.join(", "))
            }
        }
    };
}

encoder_ctrl::step_columns!(py_step_record);

/// The closed loop: encoder -> estimator -> controller -> plant (SPEC
/// section 6), built in the core from one configuration dict (the tree of
/// ``SimConfig.to_dict()``; missing keys take the paper preset).
#[pyclass(name = "Simulation", module = "encoder_ctrl._core", subclass)]
pub struct PySimulation {
    inner: Simulation,
}

#[pymethods]
impl PySimulation {
    #[new]
    fn new(config: &Bound<'_, PyAny>) -> BindResult<Self> {
        let config = to_config(config)?;
        Ok(PySimulation {
            inner: Simulation::from_config(&config)?,
        })
    }

    /// One control step.
    fn step(&mut self) -> BindResult<PyStepRecord> {
        Ok(self.inner.step()?.into())
    }

    /// ``steps`` control steps in Rust with the GIL released; the step
    /// columns by name (``step_columns()``) as numpy arrays, handed over
    /// without copies.
    ///
    /// The columns are views of one block (``RecordBlock``), so that runs of
    /// the same length reuse their memory; the bool column is a copy.
    fn _run<'py>(&mut self, py: Python<'py>, steps: u64) -> BindResult<Bound<'py, PyDict>> {
        let sim = &mut self.inner;
        let block = py.detach(|| sim.run_block(steps))?;
        let n = block.steps;
        let data = block.data.into_pyarray(py);
        let out = PyDict::new(py);
        for (i, column) in STEP_COLUMNS.iter().enumerate() {
            let slots = data.call_method1(
                "__getitem__",
                (PySlice::new(
                    py,
                    (i * n) as isize,
                    ((i + 1) * n) as isize,
                    1,
                ),),
            )?;
            let array = if column.dtype == "bool" {
                slots.call_method1("astype", (column.dtype,))?
            } else {
                slots.call_method1("view", (column.dtype,))?
            };
            out.set_item(column.name, array)?;
        }
        Ok(out)
    }

    /// ``steps`` checked by the core: an integer in ``[0, 10**9]``.
    #[staticmethod]
    fn _steps(steps: i64) -> BindResult<u64> {
        Ok(Simulation::checked_steps(steps)?)
    }

    /// Steps for ``seconds`` of simulated time: ``round(seconds / period)``.
    fn _steps_for(&self, seconds: f64) -> BindResult<u64> {
        Ok(self.inner.steps_for(seconds)?)
    }

    /// Time of the next step [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Index of the next step.
    #[getter]
    fn step_index(&self) -> u64 {
        self.inner.step_index()
    }

    /// Control period ``T`` [s].
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// Encoder resolution ``R`` [rad].
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.encoder().resolution()
    }
}
