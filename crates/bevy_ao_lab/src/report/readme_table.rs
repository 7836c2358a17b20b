//! The README's table of quality levels, recomputed from the committed run it names, so that
//! every number a game developer reads comes from one run (issue #51).
//!
//! The table follows a marker line `<!-- levels-table: report/DEVICE/RUN -->`; each row starts
//! with a level (`` `AoQuality::Fast` ``, or Bevy's SSAO High, the unit of cost) and has the
//! columns of [`Column::ALL`], each a number as the README rounds it.

use std::path::Path;

use bevy_ao::diagnostics::AoConfiguration;
use bevy_ao::{AmbientOcclusion, AoQuality};

use super::{BEVY_SSAO_RADIUS, COMPARISON_RESOLUTION, QUICK_RESOLUTION, REPORT_RADIUS};

/// The marker before the table: the run folder follows it.
const MARKER: &str = "<!-- levels-table: ";

/// Still frames a history (and a TAA camera) is scored after.
const HISTORY_FRAMES: &str = "16";

/// A column of the README's table, in order after the level's name.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    /// Time at 1920x1080 as a multiple of Bevy's SSAO High's, on a camera without TAA.
    Cost,
    /// The same on a camera with TAA, where every level keeps a history.
    CostWithTaa,
    /// Skill on the showcase (a history's after 16 still frames).
    SkillShowcase,
    /// Skill on the hard cases.
    SkillHardCases,
    /// Lit flicker of a still camera with TAA on the showcase, levels of 255.
    FlickerWithTaa,
}

impl Column {
    /// The columns, in the table's order.
    const ALL: [Column; 5] = [
        Column::Cost,
        Column::CostWithTaa,
        Column::SkillShowcase,
        Column::SkillHardCases,
        Column::FlickerWithTaa,
    ];

    /// Decimals the README shows.
    fn decimals(self) -> usize {
        match self {
            Column::Cost | Column::CostWithTaa | Column::FlickerWithTaa => 2,
            Column::SkillShowcase | Column::SkillHardCases => 3,
        }
    }
}

/// A row of the table: one of our levels, or the peer.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Level {
    Ours(AoQuality),
    BevyHigh,
}

/// The rows of a run's `results.csv`, read by column name.
struct Results {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Results {
    fn parse(csv: &str) -> Result<Self, String> {
        let mut lines = csv.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or("results.csv is empty")?
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .filter(|line| !line.is_empty())
            .map(|line| line.split(',').map(str::to_string).collect())
            .collect();
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Result<usize, String> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or(format!("results.csv has no column {name}"))
    }

    /// The first row whose named columns hold the given values, its column `value` as a number.
    fn find(&self, filters: &[(&str, String)], value: &str) -> Result<f64, String> {
        let filters: Vec<(usize, &String)> = filters
            .iter()
            .map(|(name, wanted)| Ok((self.column(name)?, wanted)))
            .collect::<Result<_, String>>()?;
        let value_column = self.column(value)?;
        self.rows
            .iter()
            .find(|row| {
                filters
                    .iter()
                    .all(|&(c, wanted)| row.get(c).is_some_and(|v| v == wanted))
            })
            .and_then(|row| row.get(value_column)?.parse::<f64>().ok())
            .ok_or(format!("no row with {filters:?} and a number in {value}"))
    }
}

/// The columns that pick the rows of a level as it runs on a camera with or without TAA;
/// `scored` picks Balanced's by the report's own row of `AmbientOcclusion::default()`, scored
/// on both cameras as a game gets it (its time with TAA is its history's row).
fn configuration_filters(level: Level, taa: bool, scored: bool) -> Vec<(&'static str, String)> {
    match level {
        Level::BevyHigh => vec![("algorithm", "bevy_ssao".into()), ("preset", "high".into())],
        Level::Ours(quality) => {
            let settings = quality.settings().on_camera(taa);
            let configuration = AoConfiguration::of(&settings);
            let is_default = quality.settings() == AmbientOcclusion::default();
            let preset = if is_default && (scored || !taa) {
                "default".to_string()
            } else {
                configuration.preset
            };
            vec![
                ("algorithm", configuration.algorithm.into()),
                ("variant", configuration.variant.into()),
                ("preset", preset),
                ("blur", configuration.blur.into()),
                ("resolution", settings.resolution.name().into()),
            ]
        }
    }
}

/// Whether our row keeps a history, told apart in the CSV by its temporal pass's time.
fn keeps_history(level: Level, taa: bool) -> bool {
    matches!(level, Level::Ours(q) if q.settings().on_camera(taa).reads_motion_vectors())
}

/// The rows that did or did not run a history (`history`), told apart by the temporal pass's
/// time: empty exactly where none ran, on a camera without TAA (a TAA camera's rows are not
/// timed per pass, so they cannot be told apart this way).
fn rows_with_history(results: &Results, history: bool) -> Result<Results, String> {
    let column = results.column("temporal_median_ms")?;
    Ok(Results {
        header: results.header.clone(),
        rows: results
            .rows
            .iter()
            .filter(|row| row.get(column).is_some_and(|v| v.is_empty() != history))
            .cloned()
            .collect(),
    })
}

/// Total median ms at 1920x1080 of the level as it runs on a camera with or without TAA (timed
/// on the sweep's plain camera, a TAA camera's history included).
fn total_ms(results: &Results, level: Level, taa: bool) -> Result<f64, String> {
    let mut filters = configuration_filters(level, taa, false);
    filters.extend([
        ("scene", "showcase".into()),
        ("taa", "off".into()),
        ("width", COMPARISON_RESOLUTION.x.to_string()),
        ("height", COMPARISON_RESOLUTION.y.to_string()),
    ]);
    rows_with_history(results, keeps_history(level, taa))?.find(&filters, "total_median_ms")
}

/// The value a column of the table shows for a level, recomputed from the run.
fn expected(results: &Results, level: Level, column: Column) -> Result<f64, String> {
    let radius = match level {
        Level::Ours(_) => REPORT_RADIUS,
        Level::BevyHigh => BEVY_SSAO_RADIUS,
    };
    let radius = format!("{radius}");
    let scored = |scene: &str, taa: bool, value: &str| {
        let mut filters = configuration_filters(level, taa, true);
        // A TAA camera and a history are scored after their still frames, the rest at once.
        let frames = match taa || keeps_history(level, taa) {
            true => HISTORY_FRAMES,
            false => "1",
        };
        filters.extend([
            ("scene", scene.to_string()),
            ("taa", if taa { "on" } else { "off" }.into()),
            ("camera", "still".into()),
            ("frames", frames.into()),
            ("radius", radius.clone()),
            ("width", QUICK_RESOLUTION.x.to_string()),
        ]);
        match taa {
            true => results.find(&filters, value),
            false => rows_with_history(results, keeps_history(level, false))?.find(&filters, value),
        }
    };
    let bevy_high = |taa| total_ms(results, Level::BevyHigh, taa);
    match column {
        Column::Cost => Ok(total_ms(results, level, false)? / bevy_high(false)?),
        Column::CostWithTaa => Ok(total_ms(results, level, true)? / bevy_high(true)?),
        Column::SkillShowcase => scored("showcase", false, "skill"),
        Column::SkillHardCases => scored("hard_cases", false, "skill"),
        Column::FlickerWithTaa => scored("showcase", true, "flicker_lit"),
    }
}

/// The level a table row names, if it is one.
fn level_of(cell: &str) -> Option<Level> {
    if cell.contains("Bevy") && cell.contains("High") {
        return Some(Level::BevyHigh);
    }
    AoQuality::ALL
        .into_iter()
        .find(|q| cell.contains(&format!("`AoQuality::{q:?}`")))
        .map(Level::Ours)
}

/// The results of the run the README's marker names, under `root` (the repository).
fn readme_run(readme: &str, root: &Path) -> Result<Results, String> {
    let run = readme
        .lines()
        .find_map(|line| line.strip_prefix(MARKER)?.strip_suffix(" -->"))
        .ok_or(format!("README has no `{MARKER}RUN -->` line"))?;
    let path = root.join(run).join("results.csv");
    let csv = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Results::parse(&csv)
}

/// Checks [`bevy_ao::AO_LADDER`]'s cost ratios against a run: each rung's time at 1920x1080
/// on a camera without TAA as a multiple of Bevy's SSAO High's, to the ladder's 3 decimals.
fn check_ladder(results: &Results) -> Result<(), Vec<String>> {
    let errors: Vec<String> = bevy_ao::AO_LADDER
        .iter()
        .filter_map(|&(rung, cost)| {
            let level = Level::Ours(rung);
            let run = total_ms(results, level, false)
                .and_then(|ms| Ok(ms / total_ms(results, Level::BevyHigh, false)?));
            match run {
                Ok(run) if format!("{run:.3}") == format!("{cost:.3}") => None,
                Ok(run) => Some(format!("{rung:?}: AO_LADDER {cost:.3}, run {run:.3}")),
                Err(e) => Some(format!("{rung:?}: {e}")),
            }
        })
        .collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// Checks the README's levels table against the run it names under `root` (the repository):
/// every row's every number, rounded as shown. Returns the mismatches, or why it could not.
fn check_readme_table(readme: &str, root: &Path) -> Result<(), Vec<String>> {
    let results = readme_run(readme, root).map_err(|e| vec![e])?;
    let lines = readme
        .lines()
        .skip_while(|line| !line.starts_with(MARKER))
        .skip(1);
    let mut errors = Vec::new();
    let mut seen = Vec::new();
    for line in lines.take_while(|line| line.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let Some(level) = cells.first().and_then(|cell| level_of(cell)) else {
            continue;
        };
        seen.push(level);
        if cells.len() != Column::ALL.len() + 1 {
            errors.push(format!(
                "{level:?}: {} cells, not {}",
                cells.len(),
                Column::ALL.len() + 1
            ));
            continue;
        }
        for (column, shown) in Column::ALL.into_iter().zip(&cells[1..]) {
            match expected(&results, level, column) {
                Ok(value) => {
                    let want = format!("{value:.*}", column.decimals());
                    if *shown != want {
                        errors.push(format!("{level:?} {column:?}: README {shown}, run {want}"));
                    }
                }
                Err(e) => errors.push(format!("{level:?} {column:?}: {e}")),
            }
        }
    }
    for level in AoQuality::ALL
        .map(Level::Ours)
        .into_iter()
        .chain([Level::BevyHigh])
    {
        if !seen.contains(&level) {
            errors.push(format!("the table has no row for {level:?}"));
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_readme_table_is_the_run_it_names() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
        if let Err(errors) = check_readme_table(&readme, &root) {
            panic!("README table against its run:\n{}", errors.join("\n"));
        }
    }

    /// The budget's predictions of a rung it has not run come from the README's run too.
    #[test]
    fn the_budget_ladder_is_the_readme_run() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
        let results = readme_run(&readme, &root).unwrap();
        if let Err(errors) = check_ladder(&results) {
            panic!("AO_LADDER against the README's run:\n{}", errors.join("\n"));
        }
    }

    #[test]
    fn a_number_off_by_its_last_digit_fails() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
        let marker = readme.find(MARKER).unwrap();
        let row = marker + readme[marker..].find("| `AoQuality::Balanced`").unwrap();
        let end = row + readme[row..].find('\n').unwrap();
        // The last cell is the flicker: raise its last digit by one (9 wraps to 0).
        let cell_end = row
            + readme[row..end]
                .trim_end()
                .rfind(|c: char| c.is_ascii_digit())
                .unwrap();
        let digit = readme.as_bytes()[cell_end] - b'0';
        let mut broken = readme.clone();
        broken.replace_range(cell_end..=cell_end, &((digit + 1) % 10).to_string());
        let errors = check_readme_table(&broken, &root).unwrap_err();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert!(errors[0].contains("FlickerWithTaa"), "{errors:?}");
    }
}
