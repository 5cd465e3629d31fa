//! Test helper: a tiny well-formedness checker for the SVG the plots write (balanced
//! tags, quoted attributes, valid entities, one root), and a reader of polyline points.

/// Checks `doc`; returns the element names in document order, or what is wrong.
pub fn check(doc: &str) -> Result<Vec<String>, String> {
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut roots = 0;
    let mut rest = doc;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("<?") {
            rest = skip_past(after, "?>")?;
        } else if let Some(after) = rest.strip_prefix("<!--") {
            rest = skip_past(after, "-->")?;
        } else if let Some(after) = rest.strip_prefix("</") {
            let end = after.find('>').ok_or("unterminated closing tag")?;
            let name = after[..end].trim();
            match stack.pop() {
                Some(open) if open == name => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            rest = &after[end + 1..];
        } else if let Some(after) = rest.strip_prefix('<') {
            let name_len = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == ':'))
                .ok_or("unterminated tag")?;
            let name = &after[..name_len];
            if name.is_empty() {
                return Err(format!("bad tag near {:?}", &rest[..rest.len().min(30)]));
            }
            if stack.is_empty() {
                roots += 1;
            }
            names.push(name.to_string());
            let (self_closing, tail) = attributes(&after[name_len..])?;
            if !self_closing {
                stack.push(name.to_string());
            }
            rest = tail;
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            let text = &rest[..end];
            if stack.is_empty() && !text.trim().is_empty() {
                return Err(format!("text outside the root: {text:?}"));
            }
            entities(text)?;
            rest = &rest[end..];
        }
    }
    if let Some(open) = stack.pop() {
        return Err(format!("<{open}> never closed"));
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(names)
}

fn skip_past<'a>(s: &'a str, end: &str) -> Result<&'a str, String> {
    s.find(end)
        .map(|i| &s[i + end.len()..])
        .ok_or_else(|| format!("missing {end}"))
}

/// Reads `name="value"` pairs up to `>` or `/>`; returns whether the tag self-closes.
fn attributes(mut s: &str) -> Result<(bool, &str), String> {
    let mut seen: Vec<&str> = Vec::new();
    loop {
        s = s.trim_start();
        if let Some(tail) = s.strip_prefix("/>") {
            return Ok((true, tail));
        }
        if let Some(tail) = s.strip_prefix('>') {
            return Ok((false, tail));
        }
        let eq = s.find('=').ok_or("attribute without a value")?;
        let name = &s[..eq];
        if name.is_empty() || name.contains(|c: char| c.is_whitespace() || c == '<' || c == '>') {
            return Err(format!("bad attribute name {name:?}"));
        }
        if seen.contains(&name) {
            return Err(format!("attribute {name} twice"));
        }
        seen.push(name);
        let value = s[eq + 1..]
            .strip_prefix('"')
            .ok_or("attribute value not in double quotes")?;
        let close = value.find('"').ok_or("unterminated attribute value")?;
        if value[..close].contains('<') {
            return Err("'<' in an attribute value".into());
        }
        entities(&value[..close])?;
        s = &value[close + 1..];
        if !(s.starts_with(char::is_whitespace) || s.starts_with('>') || s.starts_with("/>")) {
            return Err(format!("no space after attribute {name}"));
        }
    }
}

/// Every `&` starts one of the entities the writer emits.
fn entities(text: &str) -> Result<(), String> {
    let mut rest = text;
    while let Some(i) = rest.find('&') {
        let tail = &rest[i..];
        let ok = ["&amp;", "&lt;", "&gt;", "&quot;", "&#39;"]
            .iter()
            .any(|e| tail.starts_with(e));
        if !ok {
            return Err(format!("bare & in {:?}", &tail[..tail.len().min(20)]));
        }
        rest = &tail[1..];
    }
    Ok(())
}

/// The points of every `<polyline ...>` element carrying `class="{class}"`.
pub fn polylines(doc: &str, class: &str) -> Vec<Vec<(f64, f64)>> {
    let marker = format!("class=\"{class}\"");
    doc.split("<polyline")
        .skip(1)
        .filter_map(|element| {
            let element = &element[..element.find("/>")?];
            if !element.contains(&marker) {
                return None;
            }
            let start = element.find("points=\"")? + 8;
            let points = &element[start..start + element[start..].find('"')?];
            points
                .split(' ')
                .map(|pair| {
                    let (x, y) = pair.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_balanced_documents() {
        let doc = "<?xml version=\"1.0\"?>\n<svg a=\"1\"><g><line x=\"1\"/>t &amp; u</g><!-- c --></svg>\n";
        assert_eq!(
            check(doc),
            Ok(vec!["svg".into(), "g".into(), "line".into()])
        );
    }

    #[test]
    fn rejects_broken_documents() {
        for bad in [
            "<svg><g></svg>",
            "<svg></g>",
            "<svg><g>",
            "<svg a=1/>",
            "<svg a=\"1\"b=\"2\"/>",
            "<svg a=\"1\" a=\"2\"/>",
            "<svg>a & b</svg>",
            "<svg a=\"<\"/>",
            "<svg/><svg/>",
            "text<svg/>",
            "<svg><!-- </svg>",
        ] {
            assert!(check(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn reads_polyline_points() {
        let doc = "<svg><polyline class=\"a\" points=\"1,2 3.5,-4\"/><polyline class=\"b\" points=\"0,0\"/></svg>";
        assert_eq!(polylines(doc, "a"), vec![vec![(1.0, 2.0), (3.5, -4.0)]]);
        assert_eq!(polylines(doc, "b").len(), 1);
    }
}
