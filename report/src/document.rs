//! A report as a list of blocks, rendered to Markdown (`index.md`) and to a self-contained HTML
//! page (`index.html`) that shows the same text, tables and SVG figures.

use crate::table::{html_escape, Table};

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// Heading of level 1–3.
    Heading(u8, String),
    /// A paragraph of plain text.
    Paragraph(String),
    /// A bullet list.
    Bullets(Vec<String>),
    /// An SVG file next to the report, with its caption.
    Figure {
        file: String,
        caption: String,
    },
    Table(Table),
}

/// The report: a title and its blocks in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Document {
    pub fn new(title: impl Into<String>) -> Self {
        Document {
            title: title.into(),
            blocks: Vec::new(),
        }
    }
    pub fn heading(&mut self, level: u8, text: impl Into<String>) {
        self.blocks
            .push(Block::Heading(level.clamp(1, 3), text.into()));
    }
    pub fn para(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }
    pub fn bullets(&mut self, items: Vec<String>) {
        self.blocks.push(Block::Bullets(items));
    }
    pub fn figure(&mut self, file: impl Into<String>, caption: impl Into<String>) {
        self.blocks.push(Block::Figure {
            file: file.into(),
            caption: caption.into(),
        });
    }
    pub fn table(&mut self, table: Table) {
        self.blocks.push(Block::Table(table));
    }

    /// GitHub Markdown.
    pub fn to_markdown(&self) -> String {
        let mut out = format!("# {}\n\n", self.title);
        for block in &self.blocks {
            match block {
                Block::Heading(level, text) => {
                    out.push_str(&format!("{} {}\n\n", "#".repeat(*level as usize + 1), text))
                }
                Block::Paragraph(text) => out.push_str(&format!("{text}\n\n")),
                Block::Bullets(items) => {
                    for item in items {
                        out.push_str(&format!("- {item}\n"));
                    }
                    out.push('\n');
                }
                Block::Figure { file, caption } => {
                    out.push_str(&format!("![{caption}]({file})\n\n*{caption}*\n\n"))
                }
                Block::Table(table) => {
                    out.push_str(&table.to_markdown());
                    out.push('\n');
                }
            }
        }
        out
    }

    /// A standalone HTML page; figures are referenced as `<img>` of the SVG files beside it.
    pub fn to_html(&self) -> String {
        let mut out = format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
             <style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.45}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #999;padding:.25em .6em;text-align:right}}\
             caption{{font-weight:bold;text-align:left;padding-bottom:.3em}}figure{{margin:1.5em 0}}\
             img{{max-width:100%}}figcaption{{font-style:italic}}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            html_escape(&self.title),
            html_escape(&self.title)
        );
        for block in &self.blocks {
            match block {
                Block::Heading(level, text) => {
                    let l = *level as usize + 1;
                    out.push_str(&format!("<h{l}>{}</h{l}>\n", html_escape(text)))
                }
                Block::Paragraph(text) => out.push_str(&format!("<p>{}</p>\n", html_escape(text))),
                Block::Bullets(items) => {
                    out.push_str("<ul>\n");
                    for item in items {
                        out.push_str(&format!("<li>{}</li>\n", html_escape(item)));
                    }
                    out.push_str("</ul>\n");
                }
                Block::Figure { file, caption } => out.push_str(&format!(
                    "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                    html_escape(file),
                    html_escape(caption),
                    html_escape(caption)
                )),
                Block::Table(table) => out.push_str(&table.to_html()),
            }
        }
        out.push_str("</body>\n</html>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_formats_show_every_block() {
        let mut doc = Document::new("R & D");
        doc.heading(1, "Fig. 13");
        doc.para("a < b");
        doc.figure("f.svg", "Bode");
        let md = doc.to_markdown();
        assert!(md.starts_with("# R & D\n\n## Fig. 13\n\na < b\n\n![Bode](f.svg)"));
        let html = doc.to_html();
        assert!(html.contains("<h1>R &amp; D</h1>"));
        assert!(html.contains("<h2>Fig. 13</h2>"));
        assert!(html.contains("<p>a &lt; b</p>"));
        assert!(html.contains("<img src=\"f.svg\" alt=\"Bode\">"));
    }
}
