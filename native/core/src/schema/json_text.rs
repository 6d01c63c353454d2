//! JSON text: its syntax errors in our words, and the line and column where the value a
//! field path names starts.

/// A JSON syntax error in our words, with its line and column.
pub(super) fn syntax(e: &serde_json::Error, text: &str) -> String {
    let (line, column) = (e.line(), e.column());
    let full = e.to_string();
    let what = full.rsplit_once(" at line ").map_or(full.as_str(), |(what, _)| what);
    // The text from the error's column on (serde_json's column is of the character it stopped at).
    let here = text.lines().nth(line.saturating_sub(1)).map_or("", |l| {
        let start = l.char_indices().nth(column.saturating_sub(1)).map_or(l.len(), |(i, _)| i);
        &l[start..]
    });
    let word = |words: &[&str]| words.iter().any(|w| here.starts_with(w));
    let said = match what {
        "expected value" if word(&["NaN", "nan", "Infinity", "-Infinity", "inf", "-inf"]) => {
            "NaN and infinity are not numbers JSON can hold: write a finite number".to_string()
        }
        "expected value" if word(&["True", "False", "None"]) => "JSON writes true, false and null in lower case".into(),
        "expected value" if here.starts_with('\'') => "text must be in double quotes".into(),
        "expected value" => "a value is missing here (a number, text, list, object, true, false or null)".into(),
        "trailing comma" => "a comma before a closing bracket (JSON allows none there)".into(),
        "trailing characters" => "more text after the end of the document".into(),
        "number out of range" => format!("a number too large to hold (the largest is {:e})", f64::MAX),
        "key must be a string" => "field names must be text in double quotes".into(),
        w if w.starts_with("EOF while parsing") => {
            "the text ends too soon (a closing bracket or quote is missing)".into()
        }
        w if w.starts_with("control character") => "a line break or tab inside text (write it as \\n or \\t)".into(),
        // serde_json's own bound.
        w if w.starts_with("recursion limit") => "nested more than 128 levels deep".into(),
        w => w.replace('`', "'"),
    };
    format!("not valid JSON at line {line}, column {column}: {said}")
}

/// Line and column (1-based) where the value at `field` (a path as `At` prints it:
/// `lights[2].direction`) starts in JSON `text`, if it is there.
pub(super) fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let mut i = space(b, 0);
    for part in field.split('.') {
        let (name, mut indices) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !name.is_empty() {
            i = space(b, member(b, i, name)?);
        }
        while let Some(rest) = indices.strip_prefix('[') {
            let (index, after) = rest.split_once(']')?;
            i = space(b, element(b, i, index.parse().ok()?)?);
            indices = after;
        }
    }
    let before = &text[..i];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn space(b: &[u8], mut i: usize) -> usize {
    while b.get(i).is_some_and(u8::is_ascii_whitespace) {
        i += 1;
    }
    i
}

/// Where the value of the object's member `name` starts (the last, as serde_json keeps it);
/// the object starts at `i`.
fn member(b: &[u8], i: usize, name: &str) -> Option<usize> {
    (b.get(i) == Some(&b'{')).then_some(())?;
    let (mut i, mut found) = (i + 1, None);
    loop {
        i = space(b, i);
        match b.get(i)? {
            b'}' => return found,
            b',' => i += 1,
            b'"' => {
                let end = string_end(b, i)?;
                let key = &b[i + 1..end - 1];
                i = space(b, end);
                (b.get(i) == Some(&b':')).then_some(())?;
                i = space(b, i + 1);
                if key == name.as_bytes() {
                    found = Some(i);
                }
                i = value_end(b, i)?;
            }
            _ => return None,
        }
    }
}

/// Where element `k` of the array starting at `i` starts.
fn element(b: &[u8], i: usize, k: usize) -> Option<usize> {
    (b.get(i) == Some(&b'[')).then_some(())?;
    let (mut i, mut n) = (i + 1, 0);
    loop {
        i = space(b, i);
        match b.get(i)? {
            b']' => return None,
            b',' => i += 1,
            _ if n == k => return Some(i),
            _ => {
                i = value_end(b, i)?;
                n += 1;
            }
        }
    }
}

/// Just past the string whose opening quote is at `i`.
fn string_end(b: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'\\' => j += 2,
            b'"' => return Some(j + 1),
            _ => j += 1,
        }
    }
    None
}

/// Just past the value starting at `i`.
fn value_end(b: &[u8], i: usize) -> Option<usize> {
    match b.get(i)? {
        b'"' => string_end(b, i),
        b'{' | b'[' => {
            let (mut j, mut depth) = (i, 0usize);
            loop {
                match b.get(j)? {
                    b'"' => j = string_end(b, j)?,
                    b'{' | b'[' => {
                        depth += 1;
                        j += 1;
                    }
                    b'}' | b']' => {
                        depth -= 1;
                        j += 1;
                        if depth == 0 {
                            return Some(j);
                        }
                    }
                    _ => j += 1,
                }
            }
        }
        _ => Some(i + b[i..].iter().position(|c| b",}] \t\r\n".contains(c)).unwrap_or(b.len() - i)),
    }
}
