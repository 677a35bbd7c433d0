//! Interactive time series in the HTML report: uPlot (vendored under
//! `src/report/vendor/`, MIT) draws each chart from numbers embedded in the
//! page, with zoom by dragging (double click: back to the whole), a tooltip
//! with the values under the cursor, the series toggled from the legend and
//! the cursor shared by the charts of one group. Times are named by the
//! run's [`Clock`] in the file's time zone, whatever the viewer's is.
//! Everything is in the file: nothing is fetched when the page opens.

use std::fmt::Write;

use crate::calendar::Clock;

pub const UPLOT_JS: &str = include_str!("vendor/uPlot.iife.min.js");
pub const UPLOT_CSS: &str = include_str!("vendor/uPlot.min.css");

/// One curve (or set of bars) of a chart.
pub struct Series {
    pub label: String,
    pub values: Vec<f64>,
    /// A CSS colour.
    pub colour: String,
    /// Drawn when the page opens (else toggled on from the legend).
    pub show: bool,
    pub dashed: bool,
    /// Held from each time to the next (heat, bounds) rather than sampled.
    pub stepped: bool,
}

/// One chart: a shared x of times in seconds and its series.
pub struct Chart {
    pub title: String,
    pub unit: String,
    /// s, in the clock's seconds.
    pub time: Vec<f64>,
    pub series: Vec<Series>,
    /// Bars (a value per day) rather than lines.
    pub bars: bool,
    /// Charts of one group share their cursor and zoom.
    pub group: String,
    pub height: u32,
}

/// A number for the page: three decimals at most, `null` when there is none.
fn number(out: &mut String, v: f64) {
    if v.is_finite() {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        out.push_str(if s == "-0" { "0" } else { s });
    } else {
        out.push_str("null");
    }
}

fn numbers(out: &mut String, values: &[f64]) {
    out.push('[');
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        number(out, *v);
    }
    out.push(']');
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).expect("a string serializes")
}

/// The most rows a chart embeds: four months of hourly steps fit whole; a
/// longer or finer record is averaged down so that the page stays quick to open.
pub const MAX_ROWS: usize = 20_000;

impl Chart {
    /// At most `max` rows: each run of `k` consecutive rows as one, at its
    /// first time, with the mean of its finite values; the title says so.
    pub fn thinned(mut self, max: usize) -> Chart {
        let n = self.time.len();
        if n <= max || max == 0 {
            return self;
        }
        let k = n.div_ceil(max);
        let mean = |v: &[f64]| -> Vec<f64> {
            v.chunks(k)
                .map(|c| {
                    let finite: Vec<f64> = c.iter().copied().filter(|x| x.is_finite()).collect();
                    if finite.is_empty() {
                        f64::NAN
                    } else {
                        finite.iter().sum::<f64>() / finite.len() as f64
                    }
                })
                .collect()
        };
        self.time = self.time.iter().step_by(k).copied().collect();
        for s in &mut self.series {
            s.values = mean(&s.values);
        }
        self.title += &format!(" (each point the mean of {k} samples; the CSV holds every one)");
        self
    }

    /// The chart's data and options as JSON, for the page's script.
    pub fn to_json(&self, clock: &Clock) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            "{{\"title\":{},\"unit\":{},\"bars\":{},\"group\":{},\"height\":{},\"clock\":{},\"time\":",
            json_string(&self.title),
            json_string(&self.unit),
            self.bars,
            json_string(&self.group),
            self.height,
            clock.to_json()
        );
        numbers(&mut s, &self.time);
        s.push_str(",\"series\":[");
        for (i, series) in self.series.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            let _ = write!(
                s,
                "{{\"label\":{},\"colour\":{},\"show\":{},\"dashed\":{},\"stepped\":{},\"values\":",
                json_string(&series.label),
                json_string(&series.colour),
                series.show,
                series.dashed,
                series.stepped
            );
            numbers(&mut s, &series.values);
            s.push('}');
        }
        s.push_str("]}");
        // The JSON sits in a <script> element: no "</" may end it early.
        s.replace("</", "<\\/")
    }
}

/// A plotters colour as CSS.
pub fn css(c: plotters::style::RGBColor) -> String {
    format!("rgb({},{},{})", c.0, c.1, c.2)
}

/// The page's script: every `div.chart` drawn from the JSON inside it.
pub const SCRIPT: &str = r#"
(function () {
  "use strict";
  var charts = window.fsidCharts = [];
  var DAYS = ["Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun"];
  var MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"];
  function pad(n) { return (n < 10 ? "0" : "") + n; }
  // Times are seconds of the file's clock; its origin is a UTC date, so the
  // viewer's own time zone never shifts them.
  function parts(clock, t) {
    var d = new Date(clock.origin_ms + t * 1000);
    var day0 = Math.floor(t / 86400);
    var wd = clock.year ? (d.getUTCDay() + 6) % 7 :
      clock.weekday_shift == null ? null : ((day0 + clock.weekday_shift) % 7 + 7) % 7;
    return { d: d, wd: wd };
  }
  function date(clock, t) {
    var p = parts(clock, t);
    return (p.wd == null ? "" : DAYS[p.wd] + " ") + p.d.getUTCDate() + " " + MONTHS[p.d.getUTCMonth()] +
      (clock.year ? " " + p.d.getUTCFullYear() : "");
  }
  function hour(clock, t) {
    var d = parts(clock, t).d;
    return pad(d.getUTCHours()) + ":" + pad(d.getUTCMinutes());
  }
  function tick(clock, t) {
    var d = parts(clock, t).d;
    return d.getUTCHours() === 0 && d.getUTCMinutes() === 0 ? date(clock, t) : hour(clock, t);
  }
  // Splits at whole days (or hours when zoomed in) of the file's clock.
  function splits(u, axis, min, max) {
    var span = max - min, width = u.bbox.width / devicePixelRatio;
    var steps = [3600, 3 * 3600, 6 * 3600, 12 * 3600, 86400, 2 * 86400, 7 * 86400, 14 * 86400, 28 * 86400];
    var step = steps[steps.length - 1];
    for (var i = 0; i < steps.length; i++) {
      if (span / steps[i] <= width / 90) { step = steps[i]; break; }
    }
    var out = [];
    for (var t = Math.ceil(min / step) * step; t <= max; t += step) out.push(t);
    return out;
  }
  function tooltip(spec) {
    var box, hovered = false;
    return {
      hooks: {
        init: function (u) {
          box = document.createElement("div");
          box.className = "fsid-tooltip";
          u.over.appendChild(box);
          // Only the chart under the mouse shows its values; the others of
          // its group follow with their cursor line alone.
          u.over.addEventListener("mouseenter", function () { hovered = true; });
          u.over.addEventListener("mouseleave", function () { hovered = false; box.style.display = "none"; });
        },
        setCursor: function (u) {
          var i = u.cursor.idx;
          if (!hovered || i == null || u.cursor.left < 0) { box.style.display = "none"; return; }
          var t = u.data[0][i];
          var lines = [(spec.bars ? date(spec.clock, t) : date(spec.clock, t) + " " + hour(spec.clock, t))];
          for (var s = 1; s < u.series.length; s++) {
            var v = u.data[s][i];
            if (u.series[s].show && v != null) lines.push(u.series[s].label + ": " + v.toFixed(2) + " " + spec.unit);
          }
          box.textContent = lines.join("\n");
          box.style.display = "block";
          var left = u.cursor.left + 12, w = u.over.clientWidth;
          box.style.left = (left + 220 > w ? Math.max(0, u.cursor.left - 232) : left) + "px";
          box.style.top = Math.max(0, u.cursor.top - 10) + "px";
        }
      }
    };
  }
  function draw(div) {
    var spec = JSON.parse(div.querySelector("script").textContent);
    // Bars side by side within their day: the first to the left of its
    // middle, the second to the right.
    var pair = spec.series.length === 2;
    function bars(k) {
      return uPlot.paths.bars({ size: [pair ? 0.4 : 0.8, 40], align: pair ? (k === 0 ? -1 : 1) : 0 });
    }
    var series = [{ label: "time", value: function (u, v) { return v == null ? "-" : (spec.bars ? date(spec.clock, v) : date(spec.clock, v) + " " + hour(spec.clock, v)); } }];
    spec.series.forEach(function (s, k) {
      series.push({
        label: s.label, stroke: s.colour, show: s.show, width: spec.bars ? 0 : 1.5,
        dash: s.dashed ? [6, 4] : undefined,
        paths: spec.bars ? bars(k) : s.stepped ? uPlot.paths.stepped({ align: 1 }) : undefined,
        fill: spec.bars ? s.colour : undefined, spanGaps: false,
        value: function (u, v) { return v == null ? "-" : v.toFixed(2); }
      });
    });
    var opts = {
      title: spec.title + " [" + spec.unit + "]",
      width: Math.max(400, div.clientWidth), height: spec.height,
      cursor: { sync: { key: spec.group, setSeries: true }, drag: { x: true, y: false } },
      scales: spec.bars ?
        { x: { time: false, range: function (u, a, b) { return [a - 43200, b + 43200]; } },
          y: { range: function (u, a, b) { return [0, b > 0 ? 1.1 * b : 1]; } } } :
        { x: { time: false } },
      axes: [
        { splits: splits, values: function (u, ts) { return ts.map(function (t) { return tick(spec.clock, t); }); }, space: 90 },
        { label: spec.unit, size: 60 }
      ],
      legend: { live: true },
      plugins: [tooltip(spec)],
      series: series
    };
    var data = [spec.time].concat(spec.series.map(function (s) { return s.values; }));
    var u = new uPlot(opts, data, div);
    u.fsidTitle = spec.title;
    charts.push(u);
  }
  document.querySelectorAll("div.chart").forEach(draw);
})();
"#;

/// The style of the charts' tooltip.
pub const STYLE: &str = ".chart{margin:1em 0}.fsid-tooltip{position:absolute;display:none;\
pointer-events:none;white-space:pre;background:rgba(255,255,255,.92);border:1px solid #999;\
padding:4px 6px;font-size:12px;z-index:10;width:210px}";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_missing_ones_null() {
        let mut s = String::new();
        numbers(&mut s, &[1.0, 2.5, f64::NAN, -0.0001, 21.12345]);
        assert_eq!(s, "[1,2.5,null,0,21.123]");
    }

    #[test]
    fn a_long_chart_is_averaged_down() {
        let c = Chart {
            title: "T".into(),
            unit: "K".into(),
            time: (0..10).map(f64::from).collect(),
            series: vec![Series {
                label: "a".into(),
                values: vec![0.0, 2.0, 4.0, f64::NAN, 1.0, 1.0, 5.0, 7.0, 9.0, 9.0],
                colour: "red".into(),
                show: true,
                dashed: false,
                stepped: false,
            }],
            bars: false,
            group: "g".into(),
            height: 100,
        }
        .thinned(4);
        // Runs of three: 0..3, 3..6, 6..9, 9.
        assert_eq!(c.time, vec![0.0, 3.0, 6.0, 9.0]);
        assert_eq!(c.series[0].values, vec![2.0, 1.0, 7.0, 9.0]);
        assert!(c.title.contains("mean of 3 samples"));
    }

    #[test]
    fn a_chart_cannot_close_its_script_element() {
        let c = Chart {
            title: "</script><b>".into(),
            unit: "K".into(),
            time: vec![0.0],
            series: vec![],
            bars: false,
            group: "g".into(),
            height: 100,
        };
        let json = c.to_json(&Clock::epoch());
        assert!(!json.contains("</"));
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["title"], "</script><b>");
    }
}
