//! A call's arguments, as BOPTEST's clients send them: a JSON object
//! (`requests.put(url, json=...)`), a form (`data=...`) or the query string,
//! merged; each read as the type the route needs, with a message naming the
//! argument when it is missing or not of that type.

use std::collections::BTreeMap;

use serde_json::Value;

/// A call's arguments by name, query string and body merged.
#[derive(Debug)]
pub struct Args(pub BTreeMap<String, Value>);

impl Args {
    /// Parses the query string and the body (JSON by its content type or its first byte, else a form).
    pub fn parse(
        query: Option<&str>,
        content_type: Option<&str>,
        body: &[u8],
    ) -> Result<Args, String> {
        let mut map = BTreeMap::new();
        if let Some(q) = query {
            form(q.as_bytes(), &mut map);
        }
        let text_start = body.iter().find(|b| !b.is_ascii_whitespace());
        let json = content_type.is_some_and(|c| c.starts_with("application/json"))
            || text_start == Some(&b'{');
        if json && text_start.is_some() {
            let v: Value = serde_json::from_slice(body)
                .or_else(|e| serde_json::from_str(&quote_infinities(body)).map_err(|_| e))
                .map_err(|e| format!("the body is not valid JSON ({e})"))?;
            let Value::Object(o) = v else {
                return Err(
                    "the body is JSON but not an object: expected {\"name\": value, ...}".into(),
                );
            };
            map.extend(o);
        } else {
            form(body, &mut map);
        }
        Ok(Args(map))
    }

    fn present(&self, key: &str) -> Option<&Value> {
        self.0.get(key).filter(|v| !v.is_null())
    }

    /// A number, given as a JSON number or as text.
    pub fn number(&self, key: &str, what: &str) -> Result<f64, String> {
        let v = self
            .present(key)
            .ok_or_else(|| format!("missing argument `{key}`: expected {what}"))?;
        as_number(v).ok_or_else(|| format!("`{key}` = {v}: expected {what}"))
    }

    /// A time, s: a number as [`Args::number`] takes it, or an infinite
    /// one (`Infinity`, `-Infinity`, `inf`), which BOPTEST's clients send
    /// for "the end" (`numpy.inf` as `final_time`).
    pub fn time(&self, key: &str) -> Result<f64, String> {
        let what = "a time in seconds";
        let v = self
            .present(key)
            .ok_or_else(|| format!("missing argument `{key}`: expected {what}"))?;
        let infinite = match v {
            Value::String(s) => s.trim().parse::<f64>().ok().filter(|x| x.is_infinite()),
            _ => None,
        };
        match infinite {
            Some(x) => Ok(x),
            None => as_number(v).ok_or_else(|| format!("`{key}` = {v}: expected {what}")),
        }
    }

    /// Argument `key` as a number (`what` says which), or None when it is absent.
    pub fn optional_number(&self, key: &str, what: &str) -> Result<Option<f64>, String> {
        match self.present(key) {
            None => Ok(None),
            Some(_) => self.number(key, what).map(Some),
        }
    }

    /// Argument `key` as a string, or None when it is absent.
    pub fn optional_string(&self, key: &str) -> Result<Option<String>, String> {
        match self.present(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(format!("`{key}` = {v}: expected a string")),
        }
    }

    /// A list of names: a JSON array of strings, repeated form fields, or one string.
    pub fn names(&self, key: &str) -> Result<Vec<String>, String> {
        let bad = |v: &Value| format!("`{key}` = {v}: expected a list of point names");
        match self.present(key) {
            None => Err(format!(
                "missing argument `{key}`: expected a list of point names"
            )),
            Some(Value::String(s)) => Ok(vec![s.clone()]),
            Some(v @ Value::Array(a)) => a
                .iter()
                .map(|x| x.as_str().map(str::to_string).ok_or_else(|| bad(v)))
                .collect(),
            Some(v) => Err(bad(v)),
        }
    }
}

/// A JSON value as a number: a number, a numeric string or a boolean (0 or 1).
pub fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => s.trim().parse::<f64>().ok(),
        Value::Bool(b) => Some(*b as u8 as f64),
        _ => None,
    }
    .filter(|x| x.is_finite())
}

/// The body with Python's non-standard `Infinity`, `-Infinity` and `NaN`
/// (what `json.dumps` writes for them) quoted where they stand as values,
/// as BOPTEST's web layer does before it parses the body: they reach the
/// argument's own check as text.
fn quote_infinities(body: &[u8]) -> String {
    let text = String::from_utf8_lossy(body);
    let mut out = String::with_capacity(text.len() + 8);
    let mut in_string = false;
    let mut escaped = false;
    let mut rest = text.as_ref();
    while let Some(c) = rest.chars().next() {
        if in_string {
            in_string = escaped || c != '"';
            escaped = !escaped && c == '\\';
        } else if c == '"' {
            in_string = true;
        } else if let Some(word) = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|w| rest.starts_with(w))
        {
            out.push('"');
            out.push_str(word);
            out.push('"');
            rest = &rest[word.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// Form fields into the map; a repeated field becomes a list.
fn form(bytes: &[u8], map: &mut BTreeMap<String, Value>) {
    for (k, v) in form_urlencoded::parse(bytes) {
        let v = Value::String(v.into_owned());
        match map.get_mut(k.as_ref()) {
            Some(Value::Array(a)) => a.push(v),
            Some(old) => *old = Value::Array(vec![old.clone(), v]),
            None => {
                map.insert(k.into_owned(), v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_forms_and_queries_read_alike() {
        let j = Args::parse(
            None,
            Some("application/json"),
            br#"{"step": 900, "point_names": ["a", "b"]}"#,
        )
        .unwrap();
        let f = Args::parse(
            None,
            Some("application/x-www-form-urlencoded"),
            b"step=900&point_names=a&point_names=b",
        )
        .unwrap();
        let q = Args::parse(Some("step=900&point_names=a&point_names=b"), None, b"").unwrap();
        for a in [&j, &f, &q] {
            assert_eq!(a.number("step", "s").unwrap(), 900.0);
            assert_eq!(a.names("point_names").unwrap(), ["a", "b"]);
        }
    }

    #[test]
    fn messages_name_the_argument() {
        let a = Args::parse(None, None, br#"{"step": "soon", "x": null}"#).unwrap();
        assert_eq!(
            a.number("step", "a number of seconds").unwrap_err(),
            "`step` = \"soon\": expected a number of seconds"
        );
        assert_eq!(
            a.number("x", "a number").unwrap_err(),
            "missing argument `x`: expected a number"
        );
        assert!(Args::parse(None, Some("application/json"), b"{oops")
            .unwrap_err()
            .starts_with("the body is not valid JSON"));
        assert!(
            Args::parse(None, None, b"[1]").is_ok_and(|a| a.0.contains_key("[1]")),
            "not JSON by its first byte: a form"
        );
    }
}
