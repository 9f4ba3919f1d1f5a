//! How well styles are told apart: a confusion table of the styles songs
//! were danced to against the styles picked for them.

use crate::motion::Style;

/// Counts of songs by their real style (rows) and the style picked (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Confusion {
    /// The styles of the rows and columns, in order.
    pub styles: Vec<Style>,
    /// `counts[real][picked]`.
    pub counts: Vec<Vec<usize>>,
}

impl Confusion {
    /// The table of `pairs` (real style, picked style), over every style
    /// either names, the dataset's four first.
    pub fn of(pairs: &[(Style, Style)]) -> Confusion {
        let mut styles: Vec<Style> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        styles.sort();
        styles.dedup();
        let index = |s: Style| styles.iter().position(|&x| x == s).unwrap_or(0);
        let mut counts = vec![vec![0; styles.len()]; styles.len()];
        for &(real, picked) in pairs {
            counts[index(real)][index(picked)] += 1;
        }
        Confusion { styles, counts }
    }

    /// Songs picked as the style they were danced to.
    pub fn right(&self) -> usize {
        (0..self.styles.len()).map(|i| self.counts[i][i]).sum()
    }

    /// Songs in the table.
    pub fn total(&self) -> usize {
        self.counts.iter().flatten().sum()
    }

    /// The table in Markdown, rows the real styles.
    pub fn markdown(&self) -> String {
        let names: Vec<&str> = self.styles.iter().map(|s| s.name()).collect();
        let mut out = format!("| danced \\ picked | {} |\n", names.join(" | "));
        out += &format!("|---|{}\n", "---:|".repeat(names.len()));
        for (name, row) in names.iter().zip(&self.counts) {
            let cells: Vec<String> = row.iter().map(|c| c.to_string()).collect();
            out += &format!("| {name} | {} |\n", cells.join(" | "));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_counts_each_pair_once() {
        let pairs = [
            (Style::WALTZ, Style::WALTZ),
            (Style::WALTZ, Style::WALTZ),
            (Style::RUMBA, Style::WALTZ),
            (Style::TANGO, Style::CHA_CHA),
        ];
        let c = Confusion::of(&pairs);
        assert_eq!(
            c.styles,
            [Style::WALTZ, Style::TANGO, Style::CHA_CHA, Style::RUMBA]
        );
        assert_eq!(c.right(), 2);
        assert_eq!(c.total(), 4);
        assert_eq!(c.counts[3][0], 1);
        let md = c.markdown();
        assert!(md.contains("| rumba | 1 | 0 | 0 | 0 |"), "{md}");
    }
}
