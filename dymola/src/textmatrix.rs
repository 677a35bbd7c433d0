//! Dymola's text matrix format (dsin.txt, dsfinal.txt, dsu.txt; also
//! Modelica's CombiTimeTable files): `#1` on the first line, then matrices,
//! each a header `double name(rows,cols)` (or `float`, `int`, `char`)
//! followed by its values row by row; `#` starts a comment anywhere. A
//! `char` matrix has one line per row, the text itself.

use std::fmt::Write;

use crate::DymolaError;

/// A matrix's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Numbers, row-major.
    Numbers(Vec<f64>),
    /// Text, one string per row.
    Text(Vec<String>),
}

/// One matrix of a Dymola text file (dsin.txt, dsu.txt): its header and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// `double`, `float`, `int` or `char`.
    pub kind: String,
    /// The matrix's name.
    pub name: String,
    /// Its number of rows.
    pub rows: usize,
    /// Its number of columns.
    pub cols: usize,
    /// Row-major numbers, or one string per row.
    pub values: Values,
    /// The comment after each numeric row, kept so that a rewritten dsin.txt stays readable.
    pub comments: Vec<String>,
}

impl Matrix {
    /// A `double` matrix of `rows` x `cols` row-major `values`.
    pub fn numbers(name: &str, rows: usize, cols: usize, values: Vec<f64>) -> Self {
        Self {
            kind: "double".into(),
            name: name.into(),
            rows,
            cols,
            values: Values::Numbers(values),
            comments: vec![String::new(); rows],
        }
    }

    /// A `char` matrix, one row per line.
    pub fn text(name: &str, lines: Vec<String>) -> Self {
        let cols = lines.iter().map(|l| l.len()).max().unwrap_or(0).max(1);
        Self {
            kind: "char".into(),
            name: name.into(),
            rows: lines.len(),
            cols,
            values: Values::Text(lines),
            comments: Vec::new(),
        }
    }

    /// The number at (`row`, `col`), if the matrix has numbers there.
    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        match &self.values {
            Values::Numbers(v) if row < self.rows && col < self.cols => {
                Some(v[row * self.cols + col])
            }
            _ => None,
        }
    }

    /// Sets the number at (`row`, `col`); nothing for a text matrix.
    pub fn set(&mut self, row: usize, col: usize, value: f64) {
        if let Values::Numbers(v) = &mut self.values {
            v[row * self.cols + col] = value;
        }
    }

    /// The rows of a text matrix (none for numbers).
    pub fn lines(&self) -> &[String] {
        match &self.values {
            Values::Text(l) => l,
            Values::Numbers(_) => &[],
        }
    }
}

/// Every matrix of a file, in order.
pub fn parse(text: &str, file: &str) -> Result<Vec<Matrix>, DymolaError> {
    let bad = |line: usize, message: String| DymolaError::Format {
        file: file.into(),
        line,
        message,
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    let mut out = Vec::new();
    while i < lines.len() {
        let code = strip_comment(lines[i]).trim();
        i += 1;
        if code.is_empty() {
            continue;
        }
        let (kind, name, rows, cols) = header(code).ok_or_else(|| {
            bad(
                i,
                format!("expected a matrix header like `double name(rows,cols)`, found `{code}`"),
            )
        })?;
        if kind == "char" {
            if i + rows > lines.len() {
                return Err(bad(
                    i,
                    format!("{name} has {rows} rows; the file ends first"),
                ));
            }
            let text = lines[i..i + rows]
                .iter()
                .map(|l| l.trim_end().to_string())
                .collect();
            i += rows;
            out.push(Matrix {
                kind,
                name,
                rows,
                cols,
                values: Values::Text(text),
                comments: Vec::new(),
            });
            continue;
        }
        let mut values = Vec::with_capacity(rows * cols);
        let mut comments = Vec::with_capacity(rows);
        while values.len() < rows * cols {
            let Some(line) = lines.get(i) else {
                return Err(bad(
                    i,
                    format!("{name}({rows},{cols}) has only {} values", values.len()),
                ));
            };
            i += 1;
            let before = values.len();
            for token in strip_comment(line).split_whitespace() {
                values.push(
                    token
                        .parse::<f64>()
                        .map_err(|_| bad(i, format!("`{token}` in {name} is not a number")))?,
                );
            }
            if values.len() > before {
                comments.push(comment(line));
            }
        }
        if values.len() != rows * cols {
            return Err(bad(
                i,
                format!("{name}({rows},{cols}) has {} values", values.len()),
            ));
        }
        comments.resize(rows, String::new());
        out.push(Matrix {
            kind,
            name,
            rows,
            cols,
            values: Values::Numbers(values),
            comments,
        });
    }
    Ok(out)
}

/// The file: `#1`, then each matrix. Numbers are written in full precision.
pub fn write(matrices: &[Matrix]) -> String {
    let mut s = String::from("#1\n");
    for m in matrices {
        let _ = writeln!(s, "{} {}({},{})", m.kind, m.name, m.rows, m.cols);
        match &m.values {
            Values::Text(lines) => lines.iter().for_each(|l| {
                let _ = writeln!(s, "{l}");
            }),
            Values::Numbers(v) => {
                for r in 0..m.rows {
                    let row: Vec<String> = v[r * m.cols..(r + 1) * m.cols]
                        .iter()
                        .map(|x| format!("{x:e}"))
                        .collect();
                    let _ = write!(s, "  {}", row.join("  "));
                    match m.comments.get(r).filter(|c| !c.is_empty()) {
                        Some(c) => {
                            let _ = writeln!(s, "  # {c}");
                        }
                        None => s.push('\n'),
                    }
                }
            }
        }
        s.push('\n');
    }
    s
}

fn strip_comment(line: &str) -> &str {
    line.split('#').next().unwrap_or("")
}

fn comment(line: &str) -> String {
    line.split_once('#')
        .map(|(_, c)| c.trim().to_string())
        .unwrap_or_default()
}

fn header(code: &str) -> Option<(String, String, usize, usize)> {
    let (kind, rest) = code.split_once(char::is_whitespace)?;
    if !["double", "float", "int", "char"].contains(&kind) {
        return None;
    }
    let (name, dims) = rest.trim().split_once('(')?;
    let (rows, cols) = dims.trim_end_matches(')').split_once(',')?;
    Some((
        kind.to_string(),
        name.trim().to_string(),
        rows.trim().parse().ok()?,
        cols.trim().parse().ok()?,
    ))
}

/// The matrix named `name`.
pub fn find<'a>(matrices: &'a [Matrix], name: &str) -> Option<&'a Matrix> {
    matrices.iter().find(|m| m.name == name)
}

/// The matrix named `name`, to change.
pub fn find_mut<'a>(matrices: &'a mut [Matrix], name: &str) -> Option<&'a mut Matrix> {
    matrices.iter_mut().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In the layout Dymola writes: comments, a char matrix, a column vector with a comment per row.
    const DSIN: &str = "#1
char Aclass(3,24)
Adymosim
1.4
Modelica experiment file


#    Experiment parameters
double experiment(7,1)
       0                   # StartTime    Time at which integration starts
    3600                   # StopTime     Time at which integration stops
       0                   # Increment    Communication step size, if > 0
       4                   # nInterval    Number of communication intervals, if > 0
 1.0000000000000000E-04    # Tolerance    Relative precision of signals for
       0                   # MaxFixedStep Maximum step size of fixed step size
       8                   # Algorithm    Integration algorithm as integer (1...28)

char initialName(2,6)
zone.T
C_zone

double initialValue(2,6)
  -1  2.9315000000000E+02  0  0  2  280   # zone.T
  -1  1.0E+06  0  0  1  280   # C_zone
";

    #[test]
    fn a_dsin_file_reads_and_round_trips() {
        let m = parse(DSIN, "dsin.txt").unwrap();
        assert_eq!(m.len(), 4);
        let e = find(&m, "experiment").unwrap();
        assert_eq!((e.rows, e.cols, e.get(1, 0)), (7, 1, Some(3600.0)));
        assert_eq!(
            e.comments[0],
            "StartTime    Time at which integration starts"
        );
        assert_eq!(
            find(&m, "initialName").unwrap().lines(),
            ["zone.T", "C_zone"]
        );
        assert_eq!(find(&m, "initialValue").unwrap().get(0, 1), Some(293.15));
        assert_eq!(find(&m, "Aclass").unwrap().lines()[0], "Adymosim");
        let again = parse(&write(&m), "again").unwrap();
        assert_eq!(again, m);
    }

    #[test]
    fn malformed_files_name_the_line() {
        let e = parse("#1\ndouble u(2,2)\n0 1\n2 x\n", "dsu.txt").unwrap_err();
        assert_eq!(e.to_string(), "dsu.txt, line 4: `x` in u is not a number");
        let e = parse("#1\ndouble u(2,2)\n0 1\n", "dsu.txt").unwrap_err();
        assert_eq!(e.to_string(), "dsu.txt, line 3: u(2,2) has only 2 values");
        let e = parse("#1\nhello\n", "dsu.txt").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("dsu.txt, line 2: expected a matrix header"),
            "{e}"
        );
    }
}
