//! Dymola's result file `dsres.mat`: MATLAB version 4 matrices, little
//! endian, in Dymola's `binTrans` layout: `Aclass`, `name` and
//! `description` (one variable per column), `dataInfo` (per variable: which
//! data matrix, its signed 1-based row there), `data_1` (parameters, start
//! and end) and `data_2` (the trajectories, one column per time, time first).

use crate::DymolaError;

/// One matrix as read: column-major doubles, or text columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Mat {
    /// The matrix's name.
    pub name: String,
    /// Its number of rows.
    pub rows: usize,
    /// Its number of columns.
    pub cols: usize,
    /// The values, column by column.
    pub data: Vec<f64>,
}

impl Mat {
    /// Column `c` as text (Dymola's names and descriptions), trailing NULs and spaces cut.
    fn column_text(&self, c: usize) -> String {
        self.data[c * self.rows..(c + 1) * self.rows]
            .iter()
            .map(|&v| v as u8 as char)
            .collect::<String>()
            .trim_end_matches(['\0', ' '])
            .to_string()
    }
}

/// Every matrix of a MATLAB v4 file's bytes (`file` names it in errors).
pub fn read_all(bytes: &[u8], file: &str) -> Result<Vec<Mat>, DymolaError> {
    let bad = |m: String| DymolaError::Result {
        file: file.into(),
        message: m,
    };
    let mut at = 0;
    let mut out = Vec::new();
    let i32_at = |b: &[u8], p: usize| -> Option<i32> {
        b.get(p..p + 4)
            .map(|s| i32::from_le_bytes(s.try_into().unwrap()))
    };
    while at < bytes.len() {
        let header: Option<Vec<i32>> = (0..5).map(|k| i32_at(bytes, at + 4 * k)).collect();
        let h = header.ok_or_else(|| bad("a matrix header is cut short".into()))?;
        let (mopt, rows, cols, imag, namelen) =
            (h[0], h[1] as usize, h[2] as usize, h[3], h[4] as usize);
        if mopt / 1000 != 0 || imag != 0 {
            return Err(bad(format!(
                "type {mopt}: expected little-endian real MATLAB v4 matrices"
            )));
        }
        at += 20;
        let name = bytes
            .get(at..at + namelen)
            .ok_or_else(|| bad("a matrix name is cut short".into()))?;
        let name = String::from_utf8_lossy(name)
            .trim_end_matches('\0')
            .to_string();
        at += namelen;
        let (size, n) = (
            [8, 4, 4, 2, 2, 1][((mopt / 10) % 10) as usize % 6],
            rows * cols,
        );
        let raw = bytes
            .get(at..at + size * n)
            .ok_or_else(|| bad(format!("{name} is cut short")))?;
        let data = (0..n)
            .map(|k| {
                let s = &raw[k * size..(k + 1) * size];
                match (mopt / 10) % 10 {
                    0 => f64::from_le_bytes(s.try_into().unwrap()),
                    1 => f32::from_le_bytes(s.try_into().unwrap()) as f64,
                    2 => i32::from_le_bytes(s.try_into().unwrap()) as f64,
                    3 => i16::from_le_bytes(s.try_into().unwrap()) as f64,
                    4 => u16::from_le_bytes(s.try_into().unwrap()) as f64,
                    _ => s[0] as f64,
                }
            })
            .collect();
        at += size * n;
        out.push(Mat {
            name,
            rows,
            cols,
            data,
        });
    }
    Ok(out)
}

/// The trajectories of a result file by variable name: (times, values per name).
pub struct Trajectories {
    /// The output times, s.
    pub time: Vec<f64>,
    names: Vec<String>,
    /// Per variable: the data matrix (1 or 2) and signed 1-based row.
    info: Vec<(usize, i64)>,
    data_1: Mat,
    data_2: Mat,
}

impl Trajectories {
    /// Reads a dsres.mat's bytes (`file` names it in errors).
    pub fn read(bytes: &[u8], file: &str) -> Result<Self, DymolaError> {
        let all = read_all(bytes, file)?;
        let get = |n: &str| {
            all.iter()
                .find(|m| m.name == n)
                .cloned()
                .ok_or_else(|| DymolaError::Result {
                    file: file.into(),
                    message: format!("no matrix `{n}`: not a Dymola result file"),
                })
        };
        let (name, info, data_1, data_2) = (
            get("name")?,
            get("dataInfo")?,
            get("data_1")?,
            get("data_2")?,
        );
        let names = (0..name.cols).map(|c| name.column_text(c)).collect();
        let info = (0..info.cols)
            .map(|c| {
                (
                    info.data[c * info.rows] as usize,
                    info.data[c * info.rows + 1] as i64,
                )
            })
            .collect();
        let time = (0..data_2.cols)
            .map(|k| data_2.data[k * data_2.rows])
            .collect();
        Ok(Self {
            time,
            names,
            info,
            data_1,
            data_2,
        })
    }

    /// The variable's value at every time (a parameter repeats its value).
    pub fn values(&self, variable: &str) -> Option<Vec<f64>> {
        let i = self.names.iter().position(|n| n == variable)?;
        let (matrix, row) = self.info[i];
        let (m, r, sign) = match matrix {
            1 => (
                &self.data_1,
                row.unsigned_abs() as usize - 1,
                row.signum() as f64,
            ),
            _ => (
                &self.data_2,
                row.unsigned_abs() as usize - 1,
                row.signum() as f64,
            ),
        };
        Some(
            (0..self.time.len())
                .map(|k| sign * m.data[k.min(m.cols - 1) * m.rows + r])
                .collect(),
        )
    }
}

/// One matrix: the header, the name, then `data`, already little-endian and column-major.
fn matrix(out: &mut Vec<u8>, name: &str, mopt: i32, rows: usize, cols: usize, data: &[u8]) {
    for v in [mopt, rows as i32, cols as i32, 0, name.len() as i32 + 1] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(name.as_bytes());
    out.push(0);
    out.extend_from_slice(data);
}

/// Text matrices are type 51 (bytes, text).
const TEXT: i32 = 51;
const INTEGERS: i32 = 20;
const DOUBLES: i32 = 0;

/// One string per column (Dymola's `name`, `description`), padded with spaces.
fn text_columns(out: &mut Vec<u8>, name: &str, columns: &[String]) {
    let rows = columns.iter().map(|c| c.len()).max().unwrap_or(0).max(1);
    let bytes: Vec<u8> = columns
        .iter()
        .flat_map(|c| {
            let mut b = c.as_bytes().to_vec();
            b.resize(rows, b' ');
            b
        })
        .collect();
    matrix(out, name, TEXT, rows, columns.len(), &bytes);
}

fn doubles(values: impl Iterator<Item = f64>) -> Vec<u8> {
    values.flat_map(f64::to_le_bytes).collect()
}

/// A result file in Dymola's layout: `parameters` in data_1, `trajectories` (time first) in data_2.
pub fn write_result(
    parameters: &[(String, f64)],
    time: &[f64],
    trajectories: &[(String, Vec<f64>)],
) -> Vec<u8> {
    let mut out = Vec::new();
    // Aclass is one string per row: stored column-major, a character of each row at a time.
    let aclass = ["Atrajectory", "1.1", "", "binTrans"];
    let width = aclass.iter().map(|l| l.len()).max().unwrap();
    let chars: Vec<u8> = (0..width)
        .flat_map(|c| aclass.map(|l| *l.as_bytes().get(c).unwrap_or(&b' ')))
        .collect();
    matrix(&mut out, "Aclass", TEXT, aclass.len(), width, &chars);
    let mut names = vec!["Time".to_string()];
    names.extend(parameters.iter().map(|p| p.0.clone()));
    names.extend(trajectories.iter().map(|t| t.0.clone()));
    text_columns(&mut out, "name", &names);
    text_columns(&mut out, "description", &vec![String::new(); names.len()]);
    // Per variable: data matrix, 1-based row, interpolation, extrapolation.
    let mut info: Vec<i32> = vec![0, 1, 0, -1];
    for k in 0..parameters.len() {
        info.extend([1, k as i32 + 2, 0, 0]);
    }
    for k in 0..trajectories.len() {
        info.extend([2, k as i32 + 2, 0, -1]);
    }
    let ints: Vec<u8> = info.iter().flat_map(|v| v.to_le_bytes()).collect();
    matrix(&mut out, "dataInfo", INTEGERS, 4, names.len(), &ints);
    let (t0, t1) = (time[0], *time.last().unwrap());
    let d1 = doubles(
        [t0, t1]
            .into_iter()
            .flat_map(|t| std::iter::once(t).chain(parameters.iter().map(|p| p.1))),
    );
    matrix(&mut out, "data_1", DOUBLES, parameters.len() + 1, 2, &d1);
    let d2 =
        doubles((0..time.len()).flat_map(|k| {
            std::iter::once(time[k]).chain(trajectories.iter().map(move |t| t.1[k]))
        }));
    matrix(
        &mut out,
        "data_2",
        DOUBLES,
        trajectories.len() + 1,
        time.len(),
        &d2,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_result_file_round_trips() {
        let bytes = write_result(
            &[("C_zone".into(), 1e6)],
            &[0.0, 1800.0, 3600.0],
            &[
                ("zone.T".into(), vec![293.15, 292.0, 291.5]),
                ("Q_heat".into(), vec![0.0, 100.0, 100.0]),
            ],
        );
        let r = Trajectories::read(&bytes, "dsres.mat").unwrap();
        assert_eq!(r.time, [0.0, 1800.0, 3600.0]);
        assert_eq!(r.values("zone.T").unwrap(), [293.15, 292.0, 291.5]);
        assert_eq!(r.values("Q_heat").unwrap(), [0.0, 100.0, 100.0]);
        assert_eq!(r.values("C_zone").unwrap(), [1e6, 1e6, 1e6]);
        assert!(r.values("nothing").is_none());
        let e = Trajectories::read(&bytes[..30], "dsres.mat").err().unwrap();
        assert!(e.to_string().contains("dsres.mat"), "{e}");
    }
}
