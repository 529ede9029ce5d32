//! Reading a scenario file: TOML parsed once, each run's tables merged over the scenario's,
//! deserialized (unknown keys and wrong types named by key path) and range-checked.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use toml::{Table, Value};

use crate::error::{Error, KeyError, KeyResult, Result};
use crate::files;
use crate::schema::{choice, Settings};
use crate::unknowns::Unknowns;

/// How a run is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Timing {
    /// The path's own timing.
    None,
    /// The error-based scaler.
    Error,
    /// The error-based scaler with the nearest-point modification.
    Nearest,
    /// Hollerbach's uniform scaling on the nominal model and limits (offline).
    Hollerbach,
    /// The torque-limited on-line baseline.
    TorqueLimited,
    /// TOPP-RA's time-optimal timing, computed outside (Python's `toppra`) and handed in.
    Toppra,
}

/// Every timing's name, as a scenario writes it.
pub const TIMINGS: [(&str, Timing); 6] = [
    ("none", Timing::None),
    ("error", Timing::Error),
    ("nearest", Timing::Nearest),
    ("hollerbach", Timing::Hollerbach),
    ("torque_limited", Timing::TorqueLimited),
    ("toppra", Timing::Toppra),
];

impl Timing {
    /// The timing's name in a scenario.
    pub fn name(&self) -> &'static str {
        TIMINGS.iter().find(|(_, k)| k == self).map_or("none", |(n, _)| n)
    }

    /// Whether the error-based scaler sets the timing.
    pub fn error_based(&self) -> bool {
        matches!(self, Timing::Error | Timing::Nearest)
    }
}

/// One run: its name, timing, resolved settings, and its merged table (for overrides).
#[derive(Debug, Clone)]
pub struct Run {
    /// Its name (also its output file's name).
    pub name: String,
    /// How it is timed.
    pub timing: Timing,
    /// Its legend in figures (`label`; default: its name).
    pub label: String,
    /// Its settings: the scenario's tables with the run's own over them.
    pub settings: Settings,
    merged: Table,
}

/// A loaded, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// The file it was read from (as given), for messages.
    pub source: String,
    /// The folder its relative paths are relative to.
    pub base_dir: PathBuf,
    /// Its runs, in file order.
    pub runs: Vec<Run>,
    /// The grid of unknowns of `compare` (`[unknowns]`).
    pub unknowns: Unknowns,
    /// The joint paths its runs have solved by inverse kinematics, for the next runs.
    pub(crate) solved: crate::build::SolvedPaths,
}

impl Scenario {
    /// Reads and checks the scenario file at `path`.
    pub fn load(path: &Path) -> Result<Self> {
        let source = path.display().to_string();
        let text = read_text(path)?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(&text, &source, &base_dir)
    }

    /// Checks a scenario given as TOML `text`; `source` names it in messages and `base_dir` is the
    /// folder its relative paths start from.
    pub fn parse(text: &str, source: &str, base_dir: &Path) -> Result<Self> {
        let mut table: Table = text.parse().map_err(|e: toml::de::Error| toml_error(source, text, &e))?;
        let file = |e: KeyError| e.in_file(source);
        let name = take_string(&mut table, "name").map_err(file)?;
        let description = take_string(&mut table, "description").map_err(file)?.unwrap_or_default();
        let name = name.ok_or_else(|| Error::new(source, "name", "is missing (the scenario's name)"))?;
        let unknowns = match table.remove("unknowns") {
            Some(Value::Table(t)) => deserialize::<Unknowns>(&t).and_then(|u| u.validate().map(|_| u)),
            Some(other) => Err(KeyError::new("", format!("must be a table, got {}", other.type_str()))),
            None => Ok(Unknowns::default()),
        };
        let unknowns = unknowns.map_err(|e| e.under("unknowns").in_file(source))?;
        friction_word_as_table(&mut table);
        let runs = match table.remove("runs") {
            Some(Value::Array(runs)) if !runs.is_empty() => runs,
            _ => return Err(Error::new(source, "runs", "needs at least one run ([[runs]] tables)")),
        };
        let mut scenario = Scenario {
            name,
            description,
            source: source.into(),
            base_dir: base_dir.into(),
            runs: Vec::new(),
            unknowns,
            solved: Default::default(),
        };
        for (i, run) in runs.into_iter().enumerate() {
            let run = scenario.run(i, run, &table).map_err(file)?;
            scenario.runs.push(run);
        }
        Ok(scenario)
    }

    fn run(&self, i: usize, value: Value, base: &Table) -> KeyResult<Run> {
        let prefix = format!("runs[{i}]");
        let Value::Table(mut own) = value else {
            return Err(KeyError::new(prefix, "must be a table ([[runs]])"));
        };
        let name = take_string(&mut own, "name").map_err(|e| e.under(&prefix))?;
        let name = name.ok_or_else(|| KeyError::new(format!("{prefix}.name"), "is missing"))?;
        check_run_name(&name).map_err(|m| KeyError::new(format!("{prefix}.name"), m))?;
        if let Some(j) = self.runs.iter().position(|r| r.name == name) {
            return Err(KeyError::new(format!("{prefix}.name"), format!("repeats the name of runs[{j}] ({name:?})")));
        }
        let timing = take_string(&mut own, "timing").map_err(|e| e.under(&prefix))?;
        let timing = timing.ok_or_else(|| {
            KeyError::new(format!("{prefix}.timing"), format!("is missing (one of {})", timing_names()))
        })?;
        let timing = parse_timing(&timing).map_err(|e| e.under(&prefix))?;
        let label = take_string(&mut own, "label").map_err(|e| e.under(&prefix))?.unwrap_or_else(|| name.clone());
        let mut merged = base.clone();
        friction_word_as_table(&mut own);
        merge(&mut merged, own.clone());
        let settings = settings_of(&merged).map_err(|e| {
            if contains(&own, &e.key) {
                e.under(&prefix)
            } else if own.is_empty() {
                e
            } else {
                KeyError::new(e.key, format!("{} (in run {name:?})", e.message))
            }
        })?;
        Ok(Run { name, timing, label, settings, merged })
    }

    /// The run called `name`.
    pub fn find(&self, name: &str) -> Result<&Run> {
        self.runs.iter().find(|r| r.name == name).ok_or_else(|| {
            let names: Vec<_> = self.runs.iter().map(|r| r.name.as_str()).collect();
            Error::new(&self.source, "runs", format!("has no run {name:?} (have: {})", names.join(", ")))
        })
    }

    /// Resolves a file name of the scenario (relative to the scenario's folder).
    pub fn resolve(&self, file: &str) -> PathBuf {
        self.base_dir.join(file)
    }

    /// What run `run`'s URDF robot accepted as given or chose by default (a negligible link's
    /// inertia projected, the default tool frame among equals), one line each; builds only the
    /// robot.
    pub fn robot_warnings(&self, run: &str) -> Result<Vec<String>> {
        let run = self.find(run)?;
        let robot = crate::build::robot(&run.settings.robot, &|f: &str| self.resolve(f))
            .map_err(|e| e.in_file(&self.source))?;
        Ok(robot.warnings)
    }

    /// The files run `run` reads besides the scenario with `overrides` applied (a row of
    /// [`Scenario::variants`]; none: the run as it is), as `(key path, file as written, resolved
    /// file)`. The unknowns (`payload`, `friction`, `limit_scale`) set the plant, never a file,
    /// and are left out: no robot is built.
    pub fn files(&self, run: &str, overrides: &[(String, Option<Value>)]) -> Result<Vec<(String, String, PathBuf)>> {
        let run = self.find(run)?;
        let unknowns = Unknowns::default().lists().map(|(name, _)| name);
        let row: Vec<_> = overrides
            .iter()
            .filter(|(key, _)| !unknowns.contains(&key.as_str()))
            .map(|(key, value)| (crate::full_key(key), value.clone()))
            .collect();
        let settings = run.with_overrides(&row).map_err(|e| e.in_file(&self.source))?;
        Ok(settings
            .files()
            .into_iter()
            .map(|(key, file)| (key.to_string(), file.to_string(), self.resolve(file)))
            .collect())
    }
}

impl Run {
    /// The run's settings with `overrides` (key path, value; `None` removes the key) applied,
    /// checked as the file's are; an error names the override's key.
    pub(crate) fn with_overrides(&self, overrides: &[(String, Option<Value>)]) -> KeyResult<Settings> {
        if overrides.is_empty() {
            return Ok(self.settings.clone());
        }
        let mut merged = self.merged.clone();
        // A new `kind` first: it clears the old kind's keys, not the row's own.
        let (kinds, rest): (Vec<_>, Vec<_>) = overrides.iter().partition(|(k, _)| k.ends_with(".kind"));
        for (key, value) in kinds.into_iter().chain(rest) {
            set(&mut merged, key, value.clone())?;
            friction_word_as_table(&mut merged);
        }
        settings_of(&merged).map_err(|e| {
            match overrides.iter().find(|(k, _)| {
                e.key == *k || e.key.starts_with(&format!("{k}.")) || e.key.starts_with(&format!("{k}["))
            }) {
                Some(_) => e,
                // A cross-field rule broken by an override names the key it checks.
                None => KeyError::new(e.key, format!("{} (with {})", e.message, describe(overrides))),
            }
        })
    }
}

fn describe(overrides: &[(String, Option<Value>)]) -> String {
    let parts: Vec<String> =
        overrides.iter().map(|(k, v)| format!("{k} = {}", v.as_ref().map_or("none".into(), shown_value))).collect();
    parts.join(", ")
}

/// An override's value for a message, its numbers short (`1e300`, not 301 digits).
fn shown_value(value: &Value) -> String {
    match value {
        Value::Float(v) => crate::schema::shown(*v),
        Value::Array(items) => format!("[{}]", items.iter().map(shown_value).collect::<Vec<_>>().join(", ")),
        other => other.to_string(),
    }
}

/// Deserializes and range-checks settings from a merged table.
fn settings_of(table: &Table) -> KeyResult<Settings> {
    let settings: Settings = deserialize(&crate::schema::with_policy_kind(table))?;
    settings.validate()?;
    Ok(settings)
}

/// serde with the key path of the first error.
pub(crate) fn deserialize<T: DeserializeOwned>(table: &Table) -> KeyResult<T> {
    serde_path_to_error::deserialize(Value::Table(table.clone())).map_err(|err| {
        let mut key = err.path().to_string();
        if key == "." {
            key.clear();
        }
        let message = err.inner().message().to_string();
        // serde names an unknown or missing key in its message; the key path should end with it.
        for (start, end, text) in
            [("unknown field `", "`", "is not a known key"), ("missing field `", "`", "is missing")]
        {
            if let Some(rest) = message.strip_prefix(start) {
                let field = rest.split(end).next().unwrap_or_default();
                let key = match key.is_empty() {
                    true => field.to_string(),
                    false if key == field || key.ends_with(&format!(".{field}")) => key,
                    false => format!("{key}.{field}"),
                };
                let hint = rest.split_once("expected ").map(|(_, e)| format!(" (expected {e})")).unwrap_or_default();
                let hint = hint.replace("expected one of", "known:");
                return KeyError::new(key, format!("{text}{hint}"));
            }
        }
        KeyError::new(key, message)
    })
}

fn read_text(path: &Path) -> Result<String> {
    files::read_text(path, files::MAX_SCENARIO_BYTES, "scenario file")
        .map_err(|message| Error::new(path.display().to_string(), "", message))
}

fn toml_error(source: &str, text: &str, err: &toml::de::Error) -> Error {
    let place = match err.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {column}: ")
        }
        None => String::new(),
    };
    Error::new(source, "", format!("is not valid TOML: {place}{}", err.message()))
}

fn take_string(table: &mut Table, key: &str) -> KeyResult<Option<String>> {
    match table.remove(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(other) => Err(KeyError::new(key, format!("must be a string, got {}", other.type_str()))),
    }
}

fn check_run_name(name: &str) -> std::result::Result<(), String> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{name:?} must be letters, digits, '_', '-' or '.' (it names the run's file), not starting with '.'"
        ))
    }
}

fn timing_names() -> String {
    TIMINGS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

fn parse_timing(name: &str) -> KeyResult<Timing> {
    let names: Vec<&str> = TIMINGS.iter().map(|(n, _)| *n).collect();
    choice("timing", name, &names)?;
    Ok(TIMINGS.iter().find(|(n, _)| *n == name).map(|(_, k)| *k).unwrap_or(Timing::None))
}

/// Deep merge: tables merge key by key, any other value replaces; a policy of another `kind`
/// replaces the whole policy table, whose keys belong to its kind.
fn merge(into: &mut Table, from: Table) {
    for (key, value) in from {
        match (into.get_mut(&key), value) {
            (Some(Value::Table(a)), Value::Table(b)) if !(key == "policy" && other_kind(a, &b)) => merge(a, b),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

/// `plant.friction = "urdf"` as the table `{ urdf = true }` it stands for, so that a run's or an
/// override's `plant.friction.viscous` (or `coulomb`) merges into it: the part given replaces
/// the URDF's, the other part stays the URDF's.
fn friction_word_as_table(table: &mut Table) {
    let Some(Value::Table(plant)) = table.get_mut("plant") else { return };
    if plant.get("friction").and_then(Value::as_str) == Some("urdf") {
        plant.insert("friction".into(), Value::Table(Table::from_iter([("urdf".to_string(), Value::Boolean(true))])));
    }
}

/// Whether policy table `new` names a `kind` other than `old`'s (the core's default if unnamed).
fn other_kind(old: &Table, new: &Table) -> bool {
    new.get("kind").is_some_and(|kind| Some(kind) != policy_kind(old).as_ref())
}

fn policy_kind(policy: &Table) -> Option<Value> {
    Some(policy.get("kind").cloned().unwrap_or_else(|| trajscale::Policy::default().kind().into()))
}

/// The segments of a key path `a.b[2].c` → `a`, `b`, `c` (indices dropped).
fn segments(key: &str) -> impl Iterator<Item = &str> {
    key.split('.').map(|s| s.split('[').next().unwrap_or(s)).filter(|s| !s.is_empty())
}

/// Whether `table` sets the key path (or a value on the way to it).
fn contains(table: &Table, key: &str) -> bool {
    let mut current = table;
    for segment in segments(key) {
        match current.get(segment) {
            None => return false,
            Some(Value::Table(t)) => current = t,
            Some(_) => return true,
        }
    }
    !key.is_empty()
}

/// Sets (or with `None` removes) the value at a dotted key path, creating tables on the way.
fn set(table: &mut Table, key: &str, value: Option<Value>) -> KeyResult<()> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty() || p.contains('[')) {
        return Err(KeyError::new(key, "is not a key path (write it as table.key, e.g. scaler.t_check)"));
    }
    let mut current = table;
    for (i, part) in parts[..parts.len() - 1].iter().enumerate() {
        let entry = current.entry(part.to_string()).or_insert_with(|| Value::Table(Table::new()));
        match entry {
            Value::Table(t) => current = t,
            _ => return Err(KeyError::new(parts[..=i].join("."), "is a value, not a table")),
        }
    }
    let last = parts[parts.len() - 1].to_string();
    let policy = parts.len() >= 2 && parts[parts.len() - 2] == "policy";
    if policy && last == "kind" && value.as_ref().is_some_and(|v| Some(v) != policy_kind(current).as_ref()) {
        // Another kind of policy: the old kind's keys do not apply to it.
        current.clear();
    }
    match value {
        Some(v) => current.insert(last, v),
        None => current.remove(&last),
    };
    Ok(())
}
