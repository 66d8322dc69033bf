//! Plain tables rendered both as GitHub Markdown and as HTML, so the two report formats show the
//! same numbers from the same source.

/// A table with a header row, body rows of preformatted cells and a caption.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub caption: String,
    pub headers: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with a caption and column headers.
    pub fn new(caption: impl Into<String>, headers: &[&str]) -> Self {
        Table {
            caption: caption.into(),
            headers: headers.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row; short rows are padded with empty cells, long rows are kept (rendered as is).
    pub fn push_row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        let mut row: Vec<String> = cells.into_iter().map(Into::into).collect();
        while row.len() < self.headers.len() {
            row.push(String::new());
        }
        self.rows.push(row);
    }

    /// GitHub-flavoured Markdown, caption in bold above the table. `|` in cells is escaped.
    pub fn to_markdown(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|").replace('\n', " ");
        let mut out = String::new();
        if !self.caption.is_empty() {
            out.push_str(&format!("**{}**\n\n", esc(&self.caption)));
        }
        let header: Vec<String> = self.headers.iter().map(|h| esc(h)).collect();
        out.push_str(&format!("| {} |\n", header.join(" | ")));
        out.push_str(&format!("|{}\n", "---|".repeat(self.headers.len().max(1))));
        for row in &self.rows {
            let cells: Vec<String> = row.iter().map(|c| esc(c)).collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        out
    }

    /// An HTML `<table>` with a `<caption>`; all text is HTML-escaped.
    pub fn to_html(&self) -> String {
        let mut out = String::from("<table>\n");
        if !self.caption.is_empty() {
            out.push_str(&format!(
                "<caption>{}</caption>\n",
                html_escape(&self.caption)
            ));
        }
        out.push_str("<thead><tr>");
        for h in &self.headers {
            out.push_str(&format!("<th>{}</th>", html_escape(h)));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for c in row {
                out.push_str(&format!("<td>{}</td>", html_escape(c)));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        out
    }
}

/// Escapes the five HTML-special characters.
pub fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_carry_the_same_cells() {
        let mut t = Table::new("T1 <x>", &["a", "b|c"]);
        t.push_row(["1", "2"]);
        t.push_row(["3"]);
        let md = t.to_markdown();
        assert_eq!(
            md,
            "**T1 <x>**\n\n| a | b\\|c |\n|---|---|\n| 1 | 2 |\n| 3 |  |\n"
        );
        let html = t.to_html();
        assert!(html.contains("<caption>T1 &lt;x&gt;</caption>"));
        assert!(html.contains("<th>b|c</th>"));
        assert!(html.contains("<tr><td>3</td><td></td></tr>"));
    }
}
