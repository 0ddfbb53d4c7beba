//! `dem2d._native`: the crate's scenes, runs and sweeps for Python. The package `dem2d`
//! (python/dem2d/__init__.py) wraps it: numpy arrays, pandas frames, docstrings. Everything a
//! run computes is the crate's, called as `dem2d run` and `dem2d sweep` call it; this file
//! only converts.
//!
//! A run steps on a thread of its own with the GIL released; Python is entered again for an
//! `on_row` callback, and by the waiting interpreter thread to run its signal handlers
//! ([`stepping`]), so that Ctrl-C stops the run cleanly, as it stops `dem2d run`, and raises
//! `KeyboardInterrupt` once the run has returned.

use std::path::PathBuf;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use dem2d::prelude::{
    members, resume_folder, run_folder, run_from, Cancel, Core, Definition, Execution, InputError,
    Observer, OutputError, Resolved, Row, Rows, RunError, Scene,
};
use dem2d::studies::sweep::Shard;
use pyo3::exceptions::{PyKeyError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A bad scene, key or value: `ValueError`, with the message `dem2d` prints.
fn input_error(e: InputError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A run that could not start (`ValueError`) or could not write (`OSError`).
fn run_error(e: RunError) -> PyErr {
    match e {
        RunError::Input(e) => input_error(e),
        RunError::Output(e) => PyOSError::new_err(e.to_string()),
    }
}

/// A scene: the contents of a scene file, with the `--set` overrides applied.
#[pyclass(module = "dem2d._native", name = "Scene", from_py_object)]
#[derive(Clone)]
struct PyScene {
    scene: Scene,
    /// The scene's file, which names it in errors and resolves a relative packing file.
    path: PathBuf,
    /// Whether `path` is a file `scene` was loaded from (with `derived_from`'s overrides),
    /// not the name of a text.
    file: bool,
}

#[pymethods]
impl PyScene {
    /// A named experiment (`dem2d list`) or a scene file's path.
    #[staticmethod]
    fn load(name_or_path: &str) -> PyResult<Self> {
        let (scene, path) = Scene::load(name_or_path, &[]).map_err(input_error)?;
        Ok(PyScene {
            scene,
            path,
            file: true,
        })
    }

    /// A scene from TOML text; `source` names it in errors.
    #[staticmethod]
    fn from_toml(text: &str, source: &str) -> PyResult<Self> {
        let mut scene = Scene::from_toml(text, source, &[]).map_err(input_error)?;
        scene
            .derived_from
            .get_or_insert_with(|| dem2d::scene::DerivedFrom {
                scene: source.to_string(),
                set: Vec::new(),
            });
        Ok(PyScene {
            scene,
            path: PathBuf::from(source),
            file: false,
        })
    }

    /// The scene with `KEY=VALUE` applied, as `--set` applies it.
    fn with_setting(&self, setting: &str) -> PyResult<Self> {
        let scene = self
            .scene
            .with_settings(&[setting.to_string()])
            .map_err(input_error)?;
        Ok(PyScene {
            scene,
            path: self.path.clone(),
            file: self.file,
        })
    }

    /// The value of a dotted key (`"contact.p_pl"`) or a table (`"contact"`), as Python values;
    /// `KeyError` for a key the scene does not have.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let table = toml::Table::try_from(&self.scene).expect("a scene serializes to a table");
        let mut value = toml::Value::Table(table);
        for part in key.split('.') {
            value = match value {
                toml::Value::Table(mut table) => table.remove(part),
                _ => None,
            }
            .ok_or_else(|| PyKeyError::new_err(key.to_string()))?;
        }
        to_python(py, &value)
    }

    /// An independent copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// The scene as TOML.
    fn to_toml(&self) -> String {
        self.scene.to_toml()
    }

    /// The scene's name and its overrides, as the figures' titles give them.
    fn label(&self) -> String {
        self.scene.label()
    }

    /// `sha256:…` of what the scene computes (`scene_hash` of `summary.json`).
    fn hash(&self) -> String {
        self.scene.hash()
    }
}

/// A TOML value as the Python value `tomllib` would give (a datetime as its text).
fn to_python<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(text) => text.into_pyobject(py)?.into_any(),
        toml::Value::Integer(n) => n.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => {
            let items: Vec<Bound<'py, PyAny>> = items
                .iter()
                .map(|v| to_python(py, v))
                .collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, value) in table {
                dict.set_item(key, to_python(py, value)?)?;
            }
            dict.into_any()
        }
    })
}

/// Calls the Python `on_row` at each recorded row with the row as a dict; stops the run when
/// it returns `False` or raises (the exception is raised once the run has returned).
struct Callback {
    function: Py<PyAny>,
    /// What the callback raised.
    raised: Option<PyErr>,
    /// Why the run is to stop.
    stop: Option<String>,
}

impl Observer for Callback {
    fn row(&mut self, row: &Row, _core: &Core) -> Result<(), OutputError> {
        if self.stop.is_some() {
            return Ok(());
        }
        let outcome = Python::attach(|py| -> PyResult<bool> {
            let dict = PyDict::new(py);
            for (name, value) in row.columns() {
                if dem2d::run::row::COUNTS.contains(&name) {
                    dict.set_item(name, value as u64)?;
                } else {
                    dict.set_item(name, value)?;
                }
            }
            let answer = self.function.call1(py, (dict,))?;
            let answer = answer.bind(py);
            // Only `False` stops; None (and anything else) goes on.
            let go_on = !answer.is_instance_of::<pyo3::types::PyBool>() || answer.extract()?;
            Ok(go_on)
        });
        match outcome {
            Ok(true) => {}
            Ok(false) => self.stop = Some("on_row returned False".into()),
            Err(e) => {
                self.stop = Some("on_row raised an exception".into());
                self.raised = Some(e);
            }
        }
        Ok(())
    }

    fn stop(&mut self) -> Option<String> {
        self.stop.clone()
    }
}

/// What a run gave: its columns, its summary (the text of `summary.json`) and its folder.
type Ran = (Vec<(&'static str, Vec<f64>)>, String, Option<PathBuf>);

/// SIGINT's number, the reason a Ctrl-C gives the run's token (as the command line's).
const SIGINT: i32 = 2;

/// How often the waiting interpreter looks for a signal while a run steps.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `body` on a thread of its own while this one, the interpreter's, waits with the GIL
/// released and every [`SIGNAL_POLL`] takes it back to run the interpreter's signal handlers:
/// Ctrl-C's `KeyboardInterrupt` sets `cancel`, the run stops cleanly at its next step, and the
/// exception is raised once it has returned. No signal handler of the process is touched.
fn stepping<T: Send>(
    py: Python<'_>,
    cancel: &Cancel,
    body: impl FnOnce() -> Result<T, RunError> + Send,
) -> PyResult<T> {
    let (outcome, interrupt) = std::thread::scope(|scope| {
        let (done, finished) = mpsc::channel::<()>();
        let worker = scope.spawn(move || {
            let outcome = body();
            drop(done);
            outcome
        });
        let mut interrupt = None;
        let mut finished = finished;
        loop {
            // The channel disconnects when the run's thread is done. (The receiver goes into
            // the GIL-free wait and back: it may be sent, not shared.)
            let (receiver, waited) = py.detach(move || {
                let waited = finished.recv_timeout(SIGNAL_POLL);
                (finished, waited)
            });
            finished = receiver;
            if waited == Err(RecvTimeoutError::Disconnected) {
                break;
            }
            if interrupt.is_none() {
                if let Err(e) = py.check_signals() {
                    cancel.request(SIGINT);
                    interrupt = Some(e);
                }
            }
        }
        let outcome = worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (outcome, interrupt)
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    outcome.map_err(run_error)
}

/// Runs `scene` on `engine` (None: the scene's `run.engine`) in memory, or into the run
/// folder `out`; calls `on_row` at each recorded row.
#[pyfunction]
#[pyo3(signature = (scene, engine=None, out=None, on_row=None))]
fn run(
    py: Python<'_>,
    scene: &PyScene,
    engine: Option<&str>,
    out: Option<PathBuf>,
    on_row: Option<Py<PyAny>>,
) -> PyResult<Ran> {
    let scene = match engine {
        None => scene.clone(),
        // As `--engine` sets it, with `--set`'s check and message.
        Some(name) => scene.with_setting(&format!("run.engine=\"{name}\""))?,
    };
    if out.is_none() {
        let record = &scene.scene.record;
        let files = [
            ("record.pairs", record.pairs != Default::default()),
            ("record.vtk_interval", record.vtk_interval > 0.0),
            ("record.dump_interval", record.dump_interval > 0.0),
            ("record.force_chains", record.force_chains),
            ("record.png", record.png),
        ];
        if let Some((key, _)) = files.iter().find(|(_, asks)| *asks) {
            return Err(PyValueError::new_err(format!(
                "{key}: the scene records files; give the run a folder, out=\"…\""
            )));
        }
    }
    let mut callback = on_row.map(|function| Callback {
        function,
        raised: None,
        stop: None,
    });
    let cancel = Cancel::new();
    let (rows, summary) = stepping(py, &cancel, || {
        // The packing too is made with the GIL released and Ctrl-C watched: a signal during
        // it stops the run at its first step.
        let resolved = Resolved::new(&scene.scene, &scene.path)?;
        let mut rows = Rows::default();
        let mut observers: Vec<&mut dyn Observer> = vec![&mut rows];
        if let Some(callback) = callback.as_mut() {
            observers.push(callback);
        }
        let summary = match &out {
            Some(out) => run_folder(&resolved, out, false, &mut observers, &cancel),
            None => run_from(&resolved, &mut observers, None, None, &cancel),
        }?;
        Ok((rows, summary))
    })?;
    // The run stopped at the callback's exception: it is raised now.
    if let Some(e) = callback.and_then(|c| c.raised) {
        return Err(e);
    }
    let summary = serde_json::to_string(&summary).expect("a summary serializes");
    Ok((rows.columns(), summary, out))
}

/// Continues the run in folder `path` from its checkpoint, with `overrides` of
/// `run.t_end`, `run.checkpoint_interval` or `run.threads`.
#[pyfunction]
#[pyo3(signature = (path, overrides=Vec::new()))]
fn resume(py: Python<'_>, path: PathBuf, overrides: Vec<String>) -> PyResult<String> {
    let cancel = Cancel::new();
    let summary = stepping(py, &cancel, || {
        resume_folder(&path, &overrides, false, &cancel)
    })?;
    Ok(serde_json::to_string(&summary).expect("a summary serializes"))
}

/// Sweeps `key` over `values` (None: the scene's `[sweep]` table) on `seeds` packings each
/// (None: one, or the table's), `jobs` runs at a time, into folder `out` (a temporary one
/// when None, removed after the tables are read); returns the text of `sweep.csv` and
/// `trends.json`, and the folder when it is kept.
#[pyfunction]
#[pyo3(signature = (scene, key=None, values=Vec::new(), seeds=None, jobs=None, out=None))]
fn sweep(
    py: Python<'_>,
    scene: &PyScene,
    key: Option<String>,
    values: Vec<String>,
    seeds: Option<u32>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> PyResult<(String, String, Option<PathBuf>)> {
    if key.is_some() && values.is_empty() {
        return Err(PyValueError::new_err("values: give one value or more"));
    }
    // The members load the scene from its file with the overrides, as `dem2d sweep SCENE
    // --set …` does; a scene made from text is written to a temporary file first.
    let text_file = match scene.file {
        true => None,
        false => Some(tempfile::tempdir().map_err(|e| PyOSError::new_err(e.to_string()))?),
    };
    let file = match &text_file {
        None => scene.path.clone(),
        Some(dir) => {
            let file = dir.path().join("scene.toml");
            let mut written = scene.scene.clone();
            written.derived_from = None;
            std::fs::write(&file, written.to_toml())
                .map_err(|e| PyOSError::new_err(e.to_string()))?;
            file
        }
    };
    let overrides = match &text_file {
        None => scene
            .scene
            .derived_from
            .as_ref()
            .map(|d| d.set.clone())
            .unwrap_or_default(),
        Some(_) => Vec::new(),
    };
    let (loaded, _) = Scene::load(&file.display().to_string(), &overrides).map_err(input_error)?;
    let temporary = match &out {
        Some(_) => None,
        None => Some(tempfile::tempdir().map_err(|e| PyOSError::new_err(e.to_string()))?),
    };
    let folder = match (&out, &temporary) {
        (Some(out), _) => out.clone(),
        (_, Some(dir)) => dir.path().join("sweep"),
        (None, None) => unreachable!("a temporary folder when none is given"),
    };
    let definition = Definition::asked(&file, &loaded, overrides, key, values, seeds, Shard::WHOLE)
        .map_err(input_error)?;
    let cancel = Cancel::new();
    let execution = Execution {
        jobs: jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        }),
        show_progress: false,
        cancel: cancel.clone(),
    };
    let outcome = stepping(py, &cancel, || {
        let members = members(&definition)?;
        dem2d::prelude::sweep(
            &definition,
            &members,
            Shard::WHOLE,
            &folder,
            false,
            &execution,
        )
    });
    outcome?;
    let read = |name: &str| {
        std::fs::read_to_string(folder.join(name)).map_err(|e| PyOSError::new_err(e.to_string()))
    };
    let (table, trends) = (read("sweep.csv")?, read("trends.json")?);
    drop((temporary, text_file));
    Ok((table, trends, out))
}

/// The named experiments, sorted: each name and its description (or why it does not load).
#[pyfunction]
fn experiments() -> Vec<(String, String)> {
    dem2d::prelude::experiments()
        .into_iter()
        .map(|(name, description)| {
            let text = description.unwrap_or_else(|e| format!("(does not load: {e})"));
            (name, text)
        })
        .collect()
}

/// The program's version and the commit it was built from.
#[pyfunction]
fn version() -> (String, Option<String>) {
    (
        dem2d::run::VERSION.to_string(),
        dem2d::run::COMMIT.map(String::from),
    )
}

#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add_class::<PyScene>()?;
    module.add_function(wrap_pyfunction!(run, module)?)?;
    module.add_function(wrap_pyfunction!(resume, module)?)?;
    module.add_function(wrap_pyfunction!(sweep, module)?)?;
    module.add_function(wrap_pyfunction!(experiments, module)?)?;
    module.add_function(wrap_pyfunction!(version, module)?)?;
    // The columns of timeseries.csv that are whole numbers, from the crate's one table.
    module.add("COUNTS", dem2d::run::row::COUNTS.to_vec())?;
    Ok(())
}
