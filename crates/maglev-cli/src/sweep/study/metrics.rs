//! The key metrics of a sweep: what each is, where its value comes from in the table, and the
//! metrics a table has columns for.

/// Where a metric's value comes from in the table.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// One column.
    Column(&'static str),
    /// The largest of `spans.<k>.<field>` over the spans.
    Spans(&'static str),
    /// The largest `ride.criteria.<k>.worst_ratio` over the limit curves.
    Criteria,
}

/// A metric a sweep is judged by.
#[derive(Debug, Clone, Copy)]
pub struct MetricSpec {
    /// Name: the plot's file stem and the metric's name in `sweep.json`.
    pub name: &'static str,
    /// What it is (plot titles, axis labels).
    pub label: &'static str,
    /// Column heading of the page's table.
    pub short: &'static str,
    /// Unit of the plotted value ("-" for none).
    pub unit: &'static str,
    source: Source,
    /// Factor from the table's SI value to `unit`.
    pub(super) scale: f64,
    /// The smallest value is the worst (the minimum gap); otherwise the largest.
    pub(super) low_is_worst: bool,
}

impl MetricSpec {
    const fn new(
        name: &'static str,
        label: &'static str,
        short: &'static str,
        unit: &'static str,
        source: Source,
    ) -> Self {
        Self {
            name,
            label,
            short,
            unit,
            source,
            scale: 1.0,
            low_is_worst: false,
        }
    }

    /// Label with its unit.
    pub(super) fn labelled(&self) -> String {
        if self.unit == "-" {
            self.label.to_string()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

/// The metrics a sweep plots and tabulates, in order (see the module documentation).
pub const METRICS: [MetricSpec; 11] = [
    MetricSpec::new(
        "max_abs_body_accel",
        "peak body vertical acceleration",
        "peak |a|",
        "m/s2",
        Source::Column("max_abs_body_accel"),
    ),
    MetricSpec::new(
        "ride_weighted_rms_wk",
        "ISO 2631-1 weighted RMS a_w (Wk)",
        "a_w (Wk)",
        "m/s2",
        Source::Column("ride.weighted_rms_wk"),
    ),
    MetricSpec::new(
        "ride_weighted_rms_wd",
        "ISO 2631-1 weighted RMS a_w (Wd)",
        "a_w (Wd)",
        "m/s2",
        Source::Column("ride.weighted_rms_wd"),
    ),
    MetricSpec::new(
        "ride_sperling_vertical",
        "Sperling index Wz, vertical",
        "Wz",
        "-",
        Source::Column("ride.sperling_vertical"),
    ),
    MetricSpec::new(
        "ride_sperling_lateral",
        "Sperling index Wz, lateral",
        "Wz lat.",
        "-",
        Source::Column("ride.sperling_lateral"),
    ),
    MetricSpec::new(
        "ride_rms_accel",
        "RMS body vertical acceleration",
        "RMS a",
        "m/s2",
        Source::Column("ride.rms_accel"),
    ),
    MetricSpec::new(
        "max_criterion_ratio",
        "worst PSD / limit ratio over the limit curves",
        "PSD / limit",
        "-",
        Source::Criteria,
    ),
    MetricSpec {
        scale: 1e3,
        low_is_worst: true,
        ..MetricSpec::new(
            "min_gap",
            "minimum air gap",
            "min gap",
            "mm",
            Source::Column("min_gap"),
        )
    },
    MetricSpec {
        scale: 1e3,
        ..MetricSpec::new(
            "max_gap",
            "maximum air gap",
            "max gap",
            "mm",
            Source::Column("max_gap"),
        )
    },
    MetricSpec::new(
        "max_dynamic_amplification",
        "largest dynamic amplification factor over spans",
        "DAF",
        "-",
        Source::Spans("dynamic_amplification"),
    ),
    MetricSpec {
        scale: 1e3,
        ..MetricSpec::new(
            "max_midspan_deflection",
            "largest mid-span deflection over spans",
            "max deflection",
            "mm",
            Source::Spans("midspan_max_deflection"),
        )
    },
];

/// A metric of this table: its definition and the columns it is read from (one, or several
/// of which the largest counts).
pub(super) struct Metric {
    pub(super) spec: MetricSpec,
    pub(super) columns: Vec<String>,
}

/// The metrics of [`METRICS`] the table (its `header`) has columns for, in order.
pub(super) fn select(header: &[String]) -> Vec<Metric> {
    METRICS
        .iter()
        .filter_map(|spec| {
            let columns: Vec<String> = header
                .iter()
                .filter(|h| {
                    let p: Vec<&str> = h.split('.').collect();
                    let numbered = |i: usize| p.get(i).is_some_and(|x| x.parse::<usize>().is_ok());
                    match spec.source {
                        Source::Column(c) => h.as_str() == c,
                        Source::Spans(field) => {
                            p.len() == 3 && p[0] == "spans" && numbered(1) && p[2] == field
                        }
                        Source::Criteria => {
                            p.len() == 4
                                && p[0] == "ride"
                                && p[1] == "criteria"
                                && numbered(2)
                                && p[3] == "worst_ratio"
                        }
                    }
                })
                .cloned()
                .collect();
            (!columns.is_empty()).then_some(Metric { spec: *spec, columns })
        })
        .collect()
}
