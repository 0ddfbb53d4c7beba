//! One self-contained HTML page: headed sections of text, tables and figures, with its style
//! inline and every figure embedded as a `data:` URI, so that the page opens from a file with no
//! network and no file beside it. Text is escaped here and nowhere else.

use base64::Engine;

/// A page being written.
pub struct Page {
    title: String,
    body: String,
}

/// The page's style: readable tables that scroll sideways when wide, figures at their width.
const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;\
color:#222}h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:.85em}\
.table{overflow-x:auto}table{border-collapse:collapse;font-size:.85em}\
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left;vertical-align:top}\
th{background:#eee}td.number{text-align:right;font-variant-numeric:tabular-nums}\
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{font-size:.85em;color:#555}.stop{padding:.5em;border-left:4px solid #2a2}\
.stop.bad{border-color:#c22}.warning{padding:.5em;border-left:4px solid #d90}";

impl Page {
    /// An empty page headed `title`.
    pub fn new(title: &str) -> Self {
        Page {
            title: title.to_string(),
            body: format!("<h1>{}</h1>\n", escape(title)),
        }
    }

    /// A section heading.
    pub fn heading(&mut self, text: &str) {
        self.body.push_str(&format!("<h2>{}</h2>\n", escape(text)));
    }

    /// A paragraph of text.
    pub fn paragraph(&mut self, text: &str) {
        self.body.push_str(&format!("<p>{}</p>\n", escape(text)));
    }

    /// A paragraph opening with `term` in emphasis: `term: text`.
    pub fn definition(&mut self, term: &str, text: &str) {
        self.body.push_str(&format!(
            "<p><em>{}</em>: {}</p>\n",
            escape(term),
            escape(text)
        ));
    }

    /// A boxed line: how the run ended (`good` or not), or a warning.
    pub fn notice(&mut self, class: Notice, text: &str) {
        let class = match class {
            Notice::Completed => "stop",
            Notice::Stopped => "stop bad",
            Notice::Warning => "warning",
        };
        self.body
            .push_str(&format!("<p class=\"{class}\">{}</p>\n", escape(text)));
    }

    /// Text as written (a TOML file), in a fixed-width block.
    pub fn preformatted(&mut self, text: &str) {
        self.body
            .push_str(&format!("<pre>{}</pre>\n", escape(text.trim_end())));
    }

    /// A list of links, each `(text, href)`; `href` relative to the page.
    pub fn links(&mut self, links: &[(String, String)]) {
        self.body.push_str("<ul>\n");
        for (text, href) in links {
            self.body.push_str(&format!(
                "<li><a href=\"{}\">{}</a></li>\n",
                escape(href),
                escape(text)
            ));
        }
        self.body.push_str("</ul>\n");
    }

    /// A table of `rows` under `header`. A cell that reads as a number is right-aligned; a long
    /// one is shown to six significant digits, its value as written in its tooltip.
    pub fn table(&mut self, header: &[String], rows: &[Vec<String>]) {
        let mut html = String::from("<div class=\"table\"><table>\n<tr>");
        for name in header {
            html.push_str(&format!("<th>{}</th>", escape(name)));
        }
        html.push_str("</tr>\n");
        for row in rows {
            html.push_str("<tr>");
            for cell in row {
                match shortened(cell) {
                    Some(short) if short == *cell => {
                        html.push_str(&format!("<td class=\"number\">{}</td>", escape(cell)))
                    }
                    Some(short) => html.push_str(&format!(
                        "<td class=\"number\" title=\"{}\">{}</td>",
                        escape(cell),
                        escape(&short)
                    )),
                    None => html.push_str(&format!("<td>{}</td>", escape(cell))),
                }
            }
            html.push_str("</tr>\n");
        }
        html.push_str("</table></div>\n");
        self.body.push_str(&html);
    }

    /// An SVG figure, embedded, captioned with its file's name.
    pub fn figure(&mut self, name: &str, svg: &[u8]) {
        let data = base64::engine::general_purpose::STANDARD.encode(svg);
        self.body.push_str(&format!(
            "<figure><img alt=\"{name}\" src=\"data:image/svg+xml;base64,{data}\">\
             <figcaption>{name}</figcaption></figure>\n",
            name = escape(name)
        ));
    }

    /// The whole page.
    pub fn finish(self) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{}</body>\n</html>\n",
            escape(&self.title),
            self.body
        )
    }
}

/// What a [`Page::notice`] tells.
#[derive(Clone, Copy)]
pub enum Notice {
    /// A run or every member completed.
    Completed,
    /// A run stopped before its end, or members did.
    Stopped,
    /// A warning.
    Warning,
}

/// `text` with HTML's special characters escaped, for text and attribute values alike.
pub fn escape(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => escaped.push_str("&amp;"),
            '<' => escaped.push_str("&lt;"),
            '>' => escaped.push_str("&gt;"),
            '"' => escaped.push_str("&quot;"),
            '\'' => escaped.push_str("&#39;"),
            c => escaped.push(c),
        }
    }
    escaped
}

/// A number as shown: to six significant digits when written longer (whole numbers and short
/// ones as written); `None` for a word or an empty cell.
fn shortened(cell: &str) -> Option<String> {
    let x: f64 = cell.parse().ok()?;
    if !x.is_finite() {
        return None;
    }
    if cell.len() <= 10 || cell.bytes().all(|b| b.is_ascii_digit() || b == b'-') {
        return Some(cell.to_string());
    }
    let magnitude = x.abs();
    Some(if magnitude == 0.0 {
        "0".into()
    } else if (1e-3..1e6).contains(&magnitude) {
        let decimals = (5 - magnitude.log10().floor() as i32).max(0) as usize;
        let text = format!("{x:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        format!("{x:.5e}")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_in_text_and_attributes() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }

    #[test]
    fn numbers_are_shown_to_six_significant_digits() {
        assert_eq!(shortened("0.000004736255538455362").unwrap(), "4.73626e-6");
        assert_eq!(shortened("17483480.71801904").unwrap(), "1.74835e7");
        assert_eq!(shortened("0.020383250309404254").unwrap(), "0.0203833");
        assert_eq!(shortened("498.4284865811893").unwrap(), "498.428");
        assert_eq!(shortened("0.00000000000").unwrap(), "0");
        assert_eq!(shortened("1e9").unwrap(), "1e9");
        assert_eq!(shortened("0.0").unwrap(), "0.0");
        assert_eq!(shortened("63345678901234").unwrap(), "63345678901234");
        assert_eq!(shortened("inf"), None);
        assert_eq!(shortened("completed"), None);
    }
}
