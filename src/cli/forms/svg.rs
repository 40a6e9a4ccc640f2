//! A hand-written SVG line chart with a log-scale y axis: the training curves of Fig. 3.
//! One polyline per series over x = 1..n (epochs); non-positive or non-finite points are
//! skipped. No plotting crate: the chart is a few dozen SVG elements.

/// Colours of the series, in order (Tableau 10).
const COLOURS: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One curve: a name, its y values at x = 1, 2, ..., and a dash pattern (`None` solid).
pub struct Series<'a> {
    pub name: &'a str,
    pub values: &'a [f64],
    pub dash: Option<&'a str>,
}

/// The chart as a complete SVG document.
pub fn line_chart_log_y(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    let (w, h) = (860.0, 520.0);
    let (left, right, top, bottom) = (80.0, 190.0, 40.0, 60.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let positive = series
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let n = series
        .iter()
        .map(|s| s.values.len())
        .max()
        .unwrap_or(0)
        .max(2);
    let (d_lo, d_hi) = if hi > 0.0 {
        let d_lo = lo.log10().floor();
        let d_hi = hi.log10().ceil().max(d_lo + 1.0);
        (d_lo, d_hi)
    } else {
        (0.0, 1.0)
    };
    let x_of = |k: usize| left + pw * (k as f64 - 1.0) / (n as f64 - 1.0);
    let y_of = |v: f64| top + ph * (d_hi - v.log10()) / (d_hi - d_lo);

    let mut s = String::new();
    s.push_str(&format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    ));
    s.push_str(&format!(
        "<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        left + pw / 2.0,
        esc(title)
    ));
    // Decade grid lines and labels.
    let mut d = d_lo;
    while d <= d_hi + 1e-9 {
        let y = y_of(10f64.powf(d));
        s.push_str(&format!(
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\n\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">1e{}</text>\n",
            left + pw,
            left - 6.0,
            y + 4.0,
            d as i64
        ));
        // Minor lines at 2 and 5 times the decade, labelled when the chart spans at most
        // two decades.
        for m in [2.0f64, 5.0] {
            let y = y_of(m * 10f64.powf(d));
            if d < d_hi - 1e-9 {
                s.push_str(&format!(
                    "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" \
                     stroke=\"#eee\"/>\n",
                    left + pw
                ));
                if d_hi - d_lo <= 2.0 {
                    s.push_str(&format!(
                        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" \
                         fill=\"#666\">{m}e{}</text>\n",
                        left - 6.0,
                        y + 4.0,
                        d as i64
                    ));
                }
            }
        }
        d += 1.0;
    }
    // x ticks: about 8 of them at round epochs.
    let step = [
        1usize, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000,
    ]
    .into_iter()
    .find(|&st| n / st <= 8)
    .unwrap_or(n.div_ceil(8));
    let mut ticks = vec![1usize];
    ticks.extend((1..=n / step).map(|k| k * step).filter(|&k| k > 1));
    for k in ticks {
        let x = x_of(k);
        s.push_str(&format!(
            "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#999\"/>\n\
             <text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{k}</text>\n",
            top + ph,
            top + ph + 5.0,
            top + ph + 18.0
        ));
    }
    s.push_str(&format!(
        "<rect x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" \
         stroke=\"#333\"/>\n\
         <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
         <text transform=\"translate(20 {:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
        left + pw / 2.0,
        h - 18.0,
        esc(x_label),
        top + ph / 2.0,
        esc(y_label)
    ));
    for (i, ser) in series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let pts: Vec<String> = ser
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite() && **v > 0.0)
            .map(|(k, v)| format!("{:.1},{:.1}", x_of(k + 1), y_of(*v)))
            .collect();
        let dash = ser
            .dash
            .map(|d| format!(" stroke-dasharray=\"{d}\""))
            .unwrap_or_default();
        if !pts.is_empty() {
            s.push_str(&format!(
                "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.8\"{dash} \
                 points=\"{}\"/>\n",
                pts.join(" ")
            ));
        }
        let ly = top + 14.0 + 20.0 * i as f64;
        let lx = left + pw + 14.0;
        s.push_str(&format!(
            "<line x1=\"{lx:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{colour}\" \
             stroke-width=\"2\"{dash}/>\n\
             <text x=\"{:.1}\" y=\"{:.1}\">{}</text>\n",
            lx + 28.0,
            lx + 34.0,
            ly + 4.0,
            esc(ser.name)
        ));
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_has_one_polyline_per_series_and_decade_labels() {
        let a = [1.0, 0.1, 0.01];
        let b = [0.5, f64::NAN, 0.05];
        let svg = line_chart_log_y(
            "t <1>",
            "epoch",
            "MSE",
            &[
                Series {
                    name: "a",
                    values: &a,
                    dash: None,
                },
                Series {
                    name: "b&c",
                    values: &b,
                    dash: Some("6 3"),
                },
            ],
        );
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains(">1e-2<") && svg.contains(">1e0<"));
        assert!(svg.contains("t &lt;1&gt;") && svg.contains("b&amp;c"));
    }
}
