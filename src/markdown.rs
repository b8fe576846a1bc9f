//! The one Markdown writer of the run summaries (`summary.md` of optimize, front and
//! robustness): a summary is built as a [`Document`] of typed blocks (headings, paragraphs,
//! bullet lists, [`Table`]s), and [`Document::render`] prints them all the same way: one blank
//! line between blocks, tables with a `|---|` rule under their header, and one newline at the
//! end.

/// A table: a header and rows of cells, each already formatted. A `|` inside a cell is the
/// caller's to escape (`\|`), as it is in any Markdown.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headings and no rows.
    pub(crate) fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        Table {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row. It must have one cell per column: a row of another width is a bug in the
    /// summary that builds it, and panics in debug builds.
    pub(crate) fn row<S: Into<String>>(
        &mut self,
        cells: impl IntoIterator<Item = S>,
    ) -> &mut Table {
        let row: Vec<String> = cells.into_iter().map(Into::into).collect();
        debug_assert_eq!(row.len(), self.header.len(), "a table row's width");
        self.rows.push(row);
        self
    }

    fn render(&self, out: &mut String) {
        let line = |out: &mut String, cells: &[String]| {
            out.push('|');
            for c in cells {
                out.push(' ');
                out.push_str(c);
                out.push_str(" |");
            }
            out.push('\n');
        };
        line(out, &self.header);
        out.push('|');
        out.push_str(&"---|".repeat(self.header.len()));
        out.push('\n');
        for r in &self.rows {
            line(out, r);
        }
    }
}

/// One block of a [`Document`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Block {
    /// `#`…`######` and its text.
    Heading(u8, String),
    /// A paragraph (it may hold Markdown inline markup, and line breaks of its own).
    Paragraph(String),
    /// A bullet list, one item per entry.
    Bullets(Vec<String>),
    /// A table.
    Table(Table),
}

/// A Markdown document: blocks in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Document {
    blocks: Vec<Block>,
}

impl Document {
    /// An empty document.
    pub(crate) fn new() -> Document {
        Document::default()
    }

    /// Append a block.
    pub(crate) fn push(&mut self, block: Block) -> &mut Document {
        self.blocks.push(block);
        self
    }

    /// Append a heading of this level (1–6).
    pub(crate) fn heading(&mut self, level: u8, text: impl Into<String>) -> &mut Document {
        self.push(Block::Heading(level.clamp(1, 6), text.into()))
    }

    /// Append a paragraph.
    pub(crate) fn paragraph(&mut self, text: impl Into<String>) -> &mut Document {
        self.push(Block::Paragraph(text.into()))
    }

    /// Append a bullet list (nothing when it is empty).
    pub(crate) fn bullets(&mut self, items: Vec<String>) -> &mut Document {
        if items.is_empty() {
            return self;
        }
        self.push(Block::Bullets(items))
    }

    /// Append a table.
    pub(crate) fn table(&mut self, table: Table) -> &mut Document {
        self.push(Block::Table(table))
    }

    /// The Markdown text: the blocks separated by one blank line, ending in one newline.
    pub(crate) fn render(&self) -> String {
        let mut out = String::new();
        for (k, b) in self.blocks.iter().enumerate() {
            if k > 0 {
                out.push('\n');
            }
            match b {
                Block::Heading(level, text) => {
                    out.push_str(&"#".repeat(usize::from(*level)));
                    out.push(' ');
                    out.push_str(text);
                    out.push('\n');
                }
                Block::Paragraph(text) => {
                    out.push_str(text.trim_end_matches('\n'));
                    out.push('\n');
                }
                Block::Bullets(items) => {
                    for i in items {
                        out.push_str("- ");
                        out.push_str(i);
                        out.push('\n');
                    }
                }
                Block::Table(t) => t.render(&mut out),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_separated_by_one_blank_line() {
        let mut doc = Document::new();
        doc.heading(2, "Runs")
            .bullets(vec!["a".into(), "b".into()])
            .bullets(Vec::new())
            .paragraph("text")
            .paragraph("end");
        assert_eq!(doc.render(), "## Runs\n\n- a\n- b\n\ntext\n\nend\n");
    }

    #[test]
    fn a_table_has_its_header_rule_and_rows() {
        let mut doc = Document::new();
        doc.heading(1, "A run");
        doc.paragraph("It finished.");
        let mut t = Table::new(["k", "\\|X\\| (m)"]);
        t.row(["1", "0.512"]);
        doc.table(t);
        assert_eq!(
            doc.render(),
            "# A run\n\nIt finished.\n\n| k | \\|X\\| (m) |\n|---|---|\n| 1 | 0.512 |\n"
        );
    }

    #[test]
    fn an_empty_table_keeps_its_header_and_rule() {
        let t = Table::new(["a", "b", "c"]);
        let mut doc = Document::new();
        doc.table(t);
        assert_eq!(doc.render(), "| a | b | c |\n|---|---|---|\n");
        assert_eq!(Document::new().render(), "");
    }
}
