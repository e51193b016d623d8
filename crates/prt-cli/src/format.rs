//! Pure formatting: records for CSV and JSON, and the table for people.
//! kW and kJ appear here only, and the names say so.

use std::borrow::Cow;
use std::fmt::Write as _;

use prt_core::batch::Outcome;
use prt_core::driving::DrivingReport;
use prt_core::{Summary, Trace};
use serde::Serialize;

/// One output row: a route's summary in kJ and kW, or its error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Record {
    pub route_id: String,
    pub length_m: Option<f64>,
    pub time_s: Option<f64>,
    pub mean_speed_mps: Option<f64>,
    pub max_speed_mps: Option<f64>,
    pub max_lateral_accel_mps2: Option<f64>,
    pub energy_net_kj: Option<f64>,
    pub energy_motoring_kj: Option<f64>,
    pub energy_braking_kj: Option<f64>,
    pub energy_aero_kj: Option<f64>,
    pub energy_loss_kj: Option<f64>,
    pub energy_grade_kj: Option<f64>,
    pub peak_power_kw: Option<f64>,
    pub mean_power_kw: Option<f64>,
    pub peak_factor: Option<f64>,
    pub error: String,
}

/// The CSV header, in order.
pub const CSV_COLUMNS: [&str; 16] = [
    "route_id",
    "length_m",
    "time_s",
    "mean_speed_mps",
    "max_speed_mps",
    "max_lateral_accel_mps2",
    "energy_net_kj",
    "energy_motoring_kj",
    "energy_braking_kj",
    "energy_aero_kj",
    "energy_loss_kj",
    "energy_grade_kj",
    "peak_power_kw",
    "mean_power_kw",
    "peak_factor",
    "error",
];

impl Record {
    pub fn from_summary(s: &Summary) -> Record {
        let kilo = |x: f64| Some(x / 1000.0);
        Record {
            route_id: s.route_id.clone(),
            length_m: Some(s.length_m),
            time_s: Some(s.time_s),
            mean_speed_mps: Some(s.mean_speed_mps),
            max_speed_mps: Some(s.max_speed_mps),
            max_lateral_accel_mps2: Some(s.max_lateral_accel_mps2),
            energy_net_kj: kilo(s.energy_net_j),
            energy_motoring_kj: kilo(s.energy_motoring_j),
            energy_braking_kj: kilo(s.energy_braking_j),
            energy_aero_kj: kilo(s.energy_aero_j),
            energy_loss_kj: kilo(s.energy_loss_j),
            energy_grade_kj: kilo(s.energy_grade_j),
            peak_power_kw: kilo(s.peak_power_w),
            mean_power_kw: kilo(s.mean_power_w),
            peak_factor: s.peak_factor.is_finite().then_some(s.peak_factor),
            error: String::new(),
        }
    }

    pub fn from_error(route_id: &str, error: &str) -> Record {
        Record {
            route_id: route_id.to_owned(),
            length_m: None,
            time_s: None,
            mean_speed_mps: None,
            max_speed_mps: None,
            max_lateral_accel_mps2: None,
            energy_net_kj: None,
            energy_motoring_kj: None,
            energy_braking_kj: None,
            energy_aero_kj: None,
            energy_loss_kj: None,
            energy_grade_kj: None,
            peak_power_kw: None,
            mean_power_kw: None,
            peak_factor: None,
            error: error.to_owned(),
        }
    }

    pub fn from_outcome(o: &Outcome) -> Record {
        match &o.result {
            Ok(e) => Record::from_summary(&e.summary),
            Err(err) => Record::from_error(&o.route_id, &err.to_string()),
        }
    }

    pub fn ok(&self) -> bool {
        self.error.is_empty()
    }
}

/// One `--json` record: the CSV's fields, then the driving's own figures
/// (its `mode` and what the mode reports) where the route ran.
#[derive(Debug, Serialize)]
pub struct JsonRecord<'a> {
    #[serde(flatten)]
    pub record: &'a Record,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub driving: Option<&'a DrivingReport>,
}

impl<'a> JsonRecord<'a> {
    /// The record of `outcome`; a record turned into an error after the
    /// run (its trace refused) carries no driving figures.
    pub fn new(record: &'a Record, outcome: &'a Outcome) -> JsonRecord<'a> {
        let driving = match &outcome.result {
            Ok(e) if record.ok() => Some(&e.driving),
            _ => None,
        };
        JsonRecord { record, driving }
    }
}

/// Up to this many routes the table has a row each; above it, totals and extremes.
pub const TABLE_ROW_LIMIT: usize = 25;

/// A figure to `decimals` places, or `-` where there is none.
pub fn opt(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.decimals$}"))
}

/// The table for a list of records (the CLI streams them into [`TableStats`]).
#[cfg(test)]
pub fn render_table(records: &[Record]) -> String {
    let mut stats = TableStats::default();
    for r in records {
        stats.add(r);
    }
    stats.render(ErrorsAt::Stderr)
}

/// Where the errors of failed routes the table has no room for can be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorsAt {
    /// In the `--csv` file's `error` column.
    Csv,
    /// In the `--json` file's `error` fields.
    Json,
    /// Only in the error lines on stderr, one per failed route.
    Stderr,
}

impl ErrorsAt {
    fn hint(self) -> &'static str {
        match self {
            ErrorsAt::Csv => "see the CSV's error column",
            ErrorsAt::Json => "see the JSON's error field",
            ErrorsAt::Stderr => "see their error lines on stderr",
        }
    }
}

/// What the table needs, gathered one record at a time, so a streamed batch
/// of millions of routes keeps only a few records: the first rows, the
/// extremes and the first failures.
#[derive(Debug, Default)]
pub struct TableStats {
    count: usize,
    failed: usize,
    first: Vec<Record>,
    failures: Vec<Record>,
    /// (lowest, highest) for energy, peak power, energy per km.
    extremes: [Option<(Record, Record)>; 3],
    length_m: f64,
    time_s: f64,
    energy_kj: f64,
}

/// A figure of a record the table ranks routes by.
type RecordKey = fn(&Record) -> Option<f64>;

const EXTREME_KEYS: [(&str, RecordKey); 3] = [
    ("energy", |r| r.energy_net_kj),
    ("peak power", |r| r.peak_power_kw),
    ("energy per km", |r| {
        Some(r.energy_net_kj? / r.length_m? * 1000.0)
    }),
];

impl TableStats {
    pub fn add(&mut self, r: &Record) {
        self.count += 1;
        if self.first.len() <= TABLE_ROW_LIMIT {
            self.first.push(r.clone());
        }
        if !r.ok() {
            self.failed += 1;
            if self.failures.len() < 5 {
                self.failures.push(r.clone());
            }
            return;
        }
        self.length_m += r.length_m.unwrap_or(0.0);
        self.time_s += r.time_s.unwrap_or(0.0);
        self.energy_kj += r.energy_net_kj.unwrap_or(0.0);
        for (slot, (_, key)) in self.extremes.iter_mut().zip(EXTREME_KEYS) {
            let v = key(r).unwrap_or(0.0);
            match slot {
                None => *slot = Some((r.clone(), r.clone())),
                Some((lo, hi)) => {
                    if v < key(lo).unwrap_or(0.0) {
                        *lo = r.clone();
                    }
                    if v > key(hi).unwrap_or(0.0) {
                        *hi = r.clone();
                    }
                }
            }
        }
    }

    pub fn all_ok(&self) -> bool {
        self.failed == 0
    }

    /// The table; `errors_at` says where the errors of failures it does not
    /// show can be read.
    pub fn render(&self, errors_at: ErrorsAt) -> String {
        let mut out = String::new();
        out.push_str(&format!(
            "{:<24} {:>9} {:>8} {:>7} {:>10} {:>9} {:>9} {:>6}\n",
            "route", "length_m", "time_s", "v_mps", "energy_kJ", "peak_kW", "mean_kW", "peak/mean"
        ));
        if self.count <= TABLE_ROW_LIMIT {
            for r in &self.first {
                out.push_str(&row(r));
            }
        } else {
            for ((label, _), slot) in EXTREME_KEYS.iter().zip(&self.extremes) {
                if let Some((lo, hi)) = slot {
                    out.push_str(&format!("lowest {label}:\n{}", row(lo)));
                    out.push_str(&format!("highest {label}:\n{}", row(hi)));
                }
            }
            for r in &self.failures {
                out.push_str(&row(r));
            }
            if self.failed > self.failures.len() {
                out.push_str(&format!(
                    "... and {} more failed routes ({})\n",
                    self.failed - self.failures.len(),
                    errors_at.hint()
                ));
            }
        }
        out.push_str(&format!(
            "total: {} routes, {} ok, {} failed; {:.3} km, {:.1} s, {:.1} kJ ({:.1} kJ/km)\n",
            self.count,
            self.count - self.failed,
            self.failed,
            self.length_m / 1000.0,
            self.time_s,
            self.energy_kj,
            if self.length_m > 0.0 {
                self.energy_kj / self.length_m * 1000.0
            } else {
                0.0
            }
        ));
        out
    }
}

fn row(r: &Record) -> String {
    if r.ok() {
        format!(
            "{:<24} {:>9} {:>8} {:>7} {:>10} {:>9} {:>9} {:>6}\n",
            truncate(&for_terminal(&r.route_id), 24),
            opt(r.length_m, 1),
            opt(r.time_s, 1),
            opt(r.mean_speed_mps, 2),
            opt(r.energy_net_kj, 1),
            opt(r.peak_power_kw, 2),
            opt(r.mean_power_kw, 2),
            opt(r.peak_factor, 1)
        )
    } else {
        error_row(&r.route_id, &r.error)
    }
}

/// A failed route's row in a table: its id in the first column, then the error.
pub fn error_row(route_id: &str, error: &str) -> String {
    format!(
        "{:<24} error: {}\n",
        truncate(&for_terminal(route_id), 24),
        for_terminal(error)
    )
}

/// `s` in at most `width` characters, cut with `…`.
pub fn truncate(s: &str, width: usize) -> String {
    if s.chars().count() <= width {
        s.to_owned()
    } else {
        let mut t: String = s.chars().take(width - 1).collect();
        t.push('…');
        t
    }
}

/// Text for a terminal: control characters (escape sequences, carriage
/// returns, newlines, DEL, C1) and the invisible marks that reorder text
/// (bidirectional overrides, isolates, marks) written as `\u{1b}`, as Rust's
/// `escape_debug` writes them, so an id or a message can neither drive the
/// terminal nor hide what it says. Files (CSV, JSON, traces) keep the exact text.
pub fn for_terminal(s: &str) -> Cow<'_, str> {
    fn hidden(c: char) -> bool {
        c.is_control()
            || matches!(c, '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
    }
    if !s.chars().any(hidden) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if hidden(c) {
            let _ = write!(out, "\\u{{{:x}}}", c as u32);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// A count with thousands separators: 1,204.
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The trace CSV header, in order.
pub const TRACE_COLUMNS: [&str; 11] = [
    "s_m",
    "t_s",
    "speed_mps",
    "accel_mps2",
    "curvature_per_m",
    "grade",
    "power_kinetic_kw",
    "power_aero_kw",
    "power_loss_kw",
    "power_grade_kw",
    "power_traction_kw",
];

/// A trace's header: [`TRACE_COLUMNS`], then its extra columns, named as
/// [`extra_column`] writes them.
pub fn trace_header(trace: &Trace) -> Vec<Cow<'static, str>> {
    TRACE_COLUMNS
        .iter()
        .map(|&c| Cow::Borrowed(c))
        .chain(trace.extra.iter().map(|c| extra_column(c.name).0))
        .collect()
}

/// How an extra column is written: powers (`_w`) in kW and energies (`_j`)
/// in kJ, named so, as the fixed columns are; anything else as it is.
pub fn extra_column(name: &'static str) -> (Cow<'static, str>, f64) {
    if let Some(stem) = name.strip_suffix("_w") {
        (Cow::Owned(format!("{stem}_kw")), 1e-3)
    } else if let Some(stem) = name.strip_suffix("_j") {
        (Cow::Owned(format!("{stem}_kj")), 1e-3)
    } else {
        (Cow::Borrowed(name), 1.0)
    }
}

/// Sample `i` of a trace into `row`, in the order of [`trace_header`].
pub fn trace_row_into(trace: &Trace, i: usize, row: &mut Vec<f64>) {
    row.clear();
    row.extend_from_slice(&[
        trace.s_m[i],
        trace.t_s[i],
        trace.speed_mps[i],
        trace.accel_mps2[i],
        trace.curvature_per_m[i],
        trace.grade[i],
        trace.power_kinetic_w[i] / 1000.0,
        trace.power_aero_w[i] / 1000.0,
        trace.power_loss_w[i] / 1000.0,
        trace.power_grade_w[i] / 1000.0,
        trace.power_traction_w[i] / 1000.0,
    ]);
    for c in &trace.extra {
        row.push(c.values[i] * extra_column(c.name).1);
    }
}

/// A file name for a route's trace: the id with anything but letters,
/// digits, '.', '-' and '_' replaced by '_', at most 100 bytes (a longer id
/// is cut and given a hash of the whole id, so two long ids stay apart).
pub fn trace_file_stem(route_id: &str) -> String {
    let s: String = route_id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s = if s.is_empty() || s.starts_with('.') {
        format!("_{s}")
    } else {
        s
    };
    if s.len() <= 100 {
        return s;
    }
    // FNV-1a of the whole id
    let hash = route_id.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    });
    format!("{}-{hash:016x}", &s[..83])
}

/// A failed route's line on stderr: the route, its index in the input, the
/// error (whose own text usually begins with the route already).
pub fn error_line(route_id: &str, index: usize, error: &str) -> String {
    let named = format!("route {route_id:?}");
    match error.strip_prefix(&named) {
        Some(rest) if rest.starts_with(" (#") => error.to_owned(),
        Some(rest) => format!("{named} (#{index}){rest}"),
        None => format!("{named} (#{index}): {error}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Extra columns follow the fixed ones, powers and energies in kW and
    /// kJ named so, other units as they are.
    #[test]
    fn extra_trace_columns_are_named_and_scaled() {
        let mut trace = Trace {
            s_m: vec![0.0],
            t_s: vec![0.0],
            speed_mps: vec![1.0],
            accel_mps2: vec![0.0],
            curvature_per_m: vec![0.0],
            grade: vec![0.0],
            power_kinetic_w: vec![2000.0],
            power_aero_w: vec![0.0],
            power_loss_w: vec![0.0],
            power_grade_w: vec![0.0],
            power_traction_w: vec![2000.0],
            extra: Vec::new(),
        };
        for (name, value) in [
            ("force_n", 250.0),
            ("supply_power_w", 5000.0),
            ("sc_deficit_j", 3000.0),
        ] {
            trace.extra.push(prt_core::power::TraceColumn {
                name,
                values: vec![value],
            });
        }
        let header = trace_header(&trace);
        assert_eq!(
            &header[..TRACE_COLUMNS.len()],
            TRACE_COLUMNS.map(Cow::Borrowed)
        );
        assert_eq!(
            &header[TRACE_COLUMNS.len()..],
            ["force_n", "supply_power_kw", "sc_deficit_kj"]
        );
        let mut row = Vec::new();
        trace_row_into(&trace, 0, &mut row);
        assert_eq!(row.len(), header.len());
        assert_eq!(row[6], 2.0);
        assert_eq!(&row[TRACE_COLUMNS.len()..], [250.0, 5.0, 3.0]);
    }

    fn summary(id: &str, energy_j: f64) -> Summary {
        Summary {
            route_id: id.into(),
            length_m: 100.0,
            time_s: 20.0,
            mean_speed_mps: 5.0,
            max_speed_mps: 8.0,
            max_lateral_accel_mps2: 1.2,
            max_accel_mps2: 1.0,
            max_decel_mps2: 1.0,
            energy_net_j: energy_j,
            energy_motoring_j: energy_j,
            energy_braking_j: 0.0,
            energy_kinetic_j: 0.0,
            energy_aero_j: 1000.0,
            energy_loss_j: energy_j - 1000.0,
            energy_grade_j: 0.0,
            peak_power_w: 9000.0,
            mean_power_w: energy_j / 20.0,
            peak_factor: 9000.0 / (energy_j / 20.0),
            sample_count: 1001,
        }
    }

    #[test]
    fn table_has_a_row_per_route_and_a_total() {
        let records = vec![
            Record::from_summary(&summary("a", 50_000.0)),
            Record::from_error("b", "route \"b\": broken"),
        ];
        let t = render_table(&records);
        assert!(t.lines().nth(1).unwrap().starts_with("a "), "{t}");
        assert!(t.contains("     50.0 "), "{t}");
        assert!(
            t.contains("b                        error: route \"b\": broken"),
            "{t}"
        );
        assert!(
            t.ends_with(
                "total: 2 routes, 1 ok, 1 failed; 0.100 km, 20.0 s, 50.0 kJ (500.0 kJ/km)\n"
            ),
            "{t}"
        );
    }

    #[test]
    fn large_batches_show_extremes_not_rows() {
        let records: Vec<Record> = (0..100)
            .map(|k| Record::from_summary(&summary(&format!("r{k}"), 1000.0 * (k + 2) as f64)))
            .collect();
        let t = render_table(&records);
        assert!(t.lines().count() < 20, "{t}");
        assert!(t.contains("lowest energy:\nr0 "), "{t}");
        assert!(t.contains("highest energy:\nr99 "), "{t}");
    }

    #[test]
    fn records_carry_kilo_units_and_empty_fields_on_error() {
        let r = Record::from_summary(&summary("a", 50_000.0));
        assert_eq!(r.energy_net_kj, Some(50.0));
        assert_eq!(r.peak_power_kw, Some(9.0));
        let e = Record::from_error("x", "bad");
        assert_eq!(e.energy_net_kj, None);
        assert!(!e.ok());
    }

    #[test]
    fn error_lines_name_the_route_once() {
        assert_eq!(
            error_line("a", 3, "route \"a\": radius 2 m"),
            "route \"a\" (#3): radius 2 m"
        );
        assert_eq!(
            error_line("a", 3, "route \"a\" (#3): unknown field"),
            "route \"a\" (#3): unknown field"
        );
        assert_eq!(
            error_line("a", 3, "limits: bad"),
            "route \"a\" (#3): limits: bad"
        );
    }

    #[test]
    fn long_ids_make_short_distinct_names() {
        let a = trace_file_stem(&"x".repeat(300));
        let b = trace_file_stem(&format!("{}y", "x".repeat(299)));
        assert!(a.len() <= 100 && b.len() <= 100);
        assert_ne!(a, b);
    }

    #[test]
    fn terminal_text_has_no_control_characters() {
        assert_eq!(for_terminal("plain -> ok"), "plain -> ok");
        assert_eq!(
            for_terminal("a\u{1b}[31mred\r\n\u{7}\u{9b}x\u{202e}y"),
            "a\\u{1b}[31mred\\u{d}\\u{a}\\u{7}\\u{9b}x\\u{202e}y"
        );
        let records = vec![
            Record::from_summary(&summary("\u{1b}]0;owned\u{7}", 50_000.0)),
            Record::from_error("\u{1b}[2J", "route \"x\": bad \u{1b}[31m"),
        ];
        let t = render_table(&records);
        assert!(!t.contains('\u{1b}') && !t.contains('\u{7}'), "{t:?}");
        assert!(t.contains("\\u{1b}]0;owned\\u{7}"), "{t}");
    }

    #[test]
    fn the_table_says_where_the_other_errors_are() {
        let records: Vec<Record> = (0..40)
            .map(|k| Record::from_error(&format!("r{k}"), "bad"))
            .collect();
        let mut stats = TableStats::default();
        for r in &records {
            stats.add(r);
        }
        assert!(
            stats
                .render(ErrorsAt::Csv)
                .contains("(see the CSV's error column)")
        );
        assert!(
            stats
                .render(ErrorsAt::Json)
                .contains("(see the JSON's error field)")
        );
        let t = stats.render(ErrorsAt::Stderr);
        assert!(
            t.contains("35 more failed routes (see their error lines on stderr)"),
            "{t}"
        );
        assert!(!t.contains("CSV"), "{t}");
    }

    #[test]
    fn counts_have_thousands_separators() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1204), "1,204");
        assert_eq!(thousands(2_250_000), "2,250,000");
    }

    #[test]
    fn trace_names_are_safe() {
        assert_eq!(trace_file_stem("A->B"), "A-_B");
        assert_eq!(trace_file_stem("../etc"), "_.._etc");
        assert_eq!(trace_file_stem(""), "_");
    }
}
