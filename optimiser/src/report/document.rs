//! `report.md`: for each study, how it was made, the paper's Tables 4 and 6 with ours beside
//! them, the figures, and which of our numbers differ from the paper's and by how much.

use super::data::{label, StudyReport, ACCELERATIONS, DISPLACEMENTS};
use super::figures::{self, Mark, Shape};
use crate::paper;
use crate::run::StudyResult;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Differences from the paper above this (%) are listed.
const NOTABLE: f64 = 5.0;

fn pct(ours: f64, theirs: f64) -> f64 {
    100.0 * (ours - theirs) / theirs
}

fn reduction(before: f64, after: f64) -> f64 {
    100.0 * (before - after) / before
}

/// Accelerations to 4 decimals (as the paper prints them), lengths to 5.
fn val(output: &str, v: f64) -> String {
    if output.starts_with('a') {
        format!("{v:.4}")
    } else {
        format!("{v:.5}")
    }
}

fn opt(v: Option<String>) -> String {
    v.unwrap_or_else(|| "-".into())
}

/// Writes the figures of every study and `DIR/report.md`; returns the files written.
pub fn write_report(
    dir: &Path,
    studies: &[(StudyResult, StudyReport)],
    command: &str,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = vec![];
    let mut md = String::new();
    writeln!(md, "# Seat suspension optimisation report\n").unwrap();
    writeln!(md, "Made by `{command}`.\n").unwrap();
    if let Some((r, _)) = studies.first() {
        writeln!(
            md,
            "FMU: `{}` (model `{}`, GUID `{}`).\n",
            r.fmu.path, r.fmu.model_name, r.fmu.guid
        )
        .unwrap();
    }
    for (r, rep) in studies {
        written.extend(study(dir, &mut md, r, rep)?);
    }
    let path = dir.join("report.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    written.push(path);
    Ok(written)
}

fn study(
    dir: &Path,
    md: &mut String,
    r: &StudyResult,
    rep: &StudyReport,
) -> Result<Vec<PathBuf>, String> {
    let s = &r.study;
    let g = &s.ga;
    let name = &s.name;
    let published = if s.is_papers() {
        paper::for_excitation(s.excitation.name())
    } else {
        None
    };
    writeln!(md, "## Study `{name}`\n").unwrap();
    writeln!(md, "- floor: {}", s.excitation.describe()).unwrap();
    writeln!(
        md,
        "- window: 0 to {} s, communication step {} s",
        s.stop_time, s.step
    )
    .unwrap();
    writeln!(md, "- objective: `{}`", s.objective).unwrap();
    let bounds: Vec<String> = s
        .params
        .iter()
        .map(|p| format!("`{}` in [{}, {}]", p.name, p.lo, p.hi))
        .collect();
    writeln!(md, "- parameters: {}", bounds.join(", ")).unwrap();
    writeln!(
        md,
        "- GA: population {}, {} generations, elite {}, crossover fraction {} (heuristic, ratio {}), uniform mutation rate {}, stall {} generations at {:e}; seed {}",
        g.population, g.generations, g.elite, g.crossover_fraction, g.crossover_ratio, g.mutation_rate, g.stall_generations, g.tolerance, s.seed
    )
    .unwrap();
    writeln!(
        md,
        "- run: {} after {} generations; {} candidates, {} simulations, {} failed; {:.2} s on {} threads\n",
        r.termination, r.generations, r.evaluations, r.simulations, r.failures, r.time, r.threads
    )
    .unwrap();

    // Table 4: the design variables.
    writeln!(md, "### Seat settings (the paper's Table 4)\n").unwrap();
    let paper_col = published.is_some();
    if paper_col {
        writeln!(
            md,
            "| setting | currently used | our optimum | paper's GA optimum | ours − paper |"
        )
        .unwrap();
        writeln!(md, "|---|---|---|---|---|").unwrap();
    } else {
        writeln!(md, "| setting | FMU start value | our optimum |").unwrap();
        writeln!(md, "|---|---|---|").unwrap();
    }
    for (i, p) in s.params.iter().enumerate() {
        let ours = r.optimum.params[i].value;
        let passive = opt(r.passive.as_ref().map(|x| format!("{}", x.params[i].value)));
        if let Some(pb) = published {
            let theirs = if p.name == "k_se" { pb.k_se } else { pb.c_se };
            writeln!(
                md,
                "| `{}` | {passive} | {ours:.1} | {theirs} | {:+.2} % |",
                p.name,
                pct(ours, theirs)
            )
            .unwrap();
        } else {
            writeln!(md, "| `{}` | {passive} | {ours:.4} |", p.name).unwrap();
        }
    }
    let obj_passive = opt(r.passive.as_ref().map(|p| format!("{:.4}", p.objective)));
    let obj_paper = opt(r
        .paper_optimum
        .as_ref()
        .map(|p| format!("{:.4}", p.objective)));
    if paper_col {
        writeln!(
            md,
            "| objective (our model) | {obj_passive} | {:.4} | {obj_paper} | {} |\n",
            r.optimum.objective,
            r.paper_optimum
                .as_ref()
                .map(|p| format!("{:+.2} %", pct(r.optimum.objective, p.objective)))
                .unwrap_or_default()
        )
        .unwrap();
    } else {
        writeln!(
            md,
            "| objective | {obj_passive} | {:.4} |\n",
            r.optimum.objective
        )
        .unwrap();
    }

    // Table 6: every segment's peak.
    writeln!(md, "### Peak responses (the paper's Table 6)\n").unwrap();
    if paper_col {
        writeln!(md, "| output | segment | passive | optimum | reduction | paper passive | paper GA | paper reduction | passive: ours − paper | optimum: ours − paper |").unwrap();
        writeln!(md, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
    } else {
        writeln!(md, "| output | segment | passive | optimum | reduction |").unwrap();
        writeln!(md, "|---|---|---|---|---|").unwrap();
    }
    let mut differences = vec![];
    for p in &r.peaks {
        let o = &p.output;
        let red = p
            .passive
            .map(|a| format!("{:.2} %", reduction(a, p.optimum)));
        write!(
            md,
            "| `{o}` | {} | {} | {} | {} |",
            label(o),
            opt(p.passive.map(|v| val(o, v))),
            val(o, p.optimum),
            opt(red)
        )
        .unwrap();
        if paper_col {
            let pr = p
                .paper_passive
                .zip(p.paper_ga)
                .map(|(a, b)| format!("{:.2} %", reduction(a, b)));
            let dp = p.passive.zip(p.paper_passive).map(|(a, b)| pct(a, b));
            let dg = p.paper_ga.map(|b| pct(p.optimum, b));
            write!(
                md,
                " {} | {} | {} | {} | {} |",
                opt(p.paper_passive.map(|v| val(o, v))),
                opt(p.paper_ga.map(|v| val(o, v))),
                opt(pr),
                opt(dp.map(|d| format!("{d:+.1} %"))),
                opt(dg.map(|d| format!("{d:+.1} %")))
            )
            .unwrap();
            for (what, d, ours, theirs) in [
                ("passive", dp, p.passive, p.paper_passive),
                ("optimum", dg, Some(p.optimum), p.paper_ga),
            ] {
                if let (Some(d), Some(a), Some(b)) = (d, ours, theirs) {
                    if d.abs() > NOTABLE {
                        differences.push(format!(
                            "`{o}` ({}), {what}: ours {} against the paper's {} ({d:+.1} %)",
                            label(o),
                            val(o, a),
                            val(o, b)
                        ));
                    }
                }
            }
        }
        writeln!(md).unwrap();
    }
    writeln!(md).unwrap();

    // Figures.
    let mut files = vec![];
    let stem = |what: &str| dir.join(format!("{name}-{what}"));
    let mut figure = |md: &mut String, paths: Vec<PathBuf>, caption: &str| {
        if let [svg, png] = &paths[..] {
            let f = |p: &PathBuf| p.file_name().unwrap().to_string_lossy().into_owned();
            writeln!(
                md,
                "![{caption}]({})\n\n*{caption}* ([SVG]({}))\n",
                f(png),
                f(svg)
            )
            .unwrap();
        }
        files.extend(paths);
    };
    writeln!(md, "### Figures\n").unwrap();
    let floor = s.excitation.name();
    let accel = figures::histories(
        &stem("accelerations"),
        &format!("Accelerations, {floor} floor: passive seat against optimum"),
        &rep.traces,
        &ACCELERATIONS,
    )?;
    figure(md, accel, &format!("Acceleration histories of the body segments and the seat, {floor} floor (the paper's Fig. {})", if floor == "step" { 5 } else { 3 }));
    if matches!(floor, "step" | "hump") && s.stop_time > 0.5 {
        // A transient: the first half second, where the peaks are, drawn large.
        let start = figures::histories(
            &stem("accelerations-start"),
            &format!("Accelerations, {floor} floor, first 0.5 s"),
            &rep.traces.until(0.5),
            &ACCELERATIONS,
        )?;
        figure(
            md,
            start,
            &format!("The same over the first 0.5 s of the {floor}"),
        );
    }
    let disp = figures::histories(
        &stem("displacements"),
        &format!("Displacements, {floor} floor: passive seat against optimum"),
        &rep.traces,
        &DISPLACEMENTS,
    )?;
    figure(md, disp, &format!("Displacement histories and seat suspension working space, {floor} floor (the paper's Figs. {} and 7)", if floor == "step" { 6 } else { 4 }));
    let conv = figures::convergence(
        &stem("convergence"),
        &format!("GA convergence, {floor} floor"),
        &r.records,
    )?;
    figure(md, conv, "Best and mean objective per generation");
    if let Some(heat) = &rep.heat {
        let mut marks = vec![Mark {
            label: format!(
                "optimum found ({:.1}, {:.1})",
                r.optimum.params[0].value, r.optimum.params[1].value
            ),
            at: (r.optimum.params[0].value, r.optimum.params[1].value),
            shape: Shape::Cross,
        }];
        if let Some(pb) = published {
            marks.push(Mark {
                label: format!("paper's optimum ({}, {})", pb.k_se, pb.c_se),
                at: (pb.k_se, pb.c_se),
                shape: Shape::Circle,
            });
        }
        if let Some(p) = &r.passive {
            marks.push(Mark {
                label: format!(
                    "passive seat ({}, {})",
                    p.params[0].value, p.params[1].value
                ),
                at: (p.params[0].value, p.params[1].value),
                shape: Shape::Triangle,
            });
        }
        let map = figures::objective_map(
            &stem("objective-map"),
            &format!(
                "Objective over ({}, {}), {floor} floor",
                heat.names[0], heat.names[1]
            ),
            heat,
            &marks,
        )?;
        figure(md, map, &format!("The objective on a {}×{} grid, computed with the FMU; the white frame is the bounds", heat.x.len(), heat.y.len()));
    }

    // Differences.
    if paper_col {
        writeln!(md, "### Where our numbers differ from the paper's\n").unwrap();
        if let Some(pb) = published {
            for (n, theirs) in [("k_se", pb.k_se), ("c_se", pb.c_se)] {
                if let Some(p) = r.optimum.params.iter().find(|p| p.name == n) {
                    let d = pct(p.value, theirs);
                    if d.abs() > NOTABLE {
                        differences.insert(0, format!("optimum `{n}`: ours {:.1} against the paper's {theirs} ({d:+.1} %)", p.value));
                    }
                }
            }
        }
        if differences.is_empty() {
            writeln!(md, "No number differs by more than {NOTABLE} %.\n").unwrap();
        } else {
            writeln!(md, "By more than {NOTABLE} %:\n").unwrap();
            for d in &differences {
                writeln!(md, "- {d}").unwrap();
            }
            writeln!(md).unwrap();
        }
        if let Some(p) = &r.paper_optimum {
            writeln!(
                md,
                "Our optimum's objective, {:.4}, is {:.2} % below our model's objective at the paper's optimum, {:.4}.\n",
                r.optimum.objective,
                reduction(p.objective, r.optimum.objective),
                p.objective
            )
            .unwrap();
        }
    }
    // Outputs the figures would show but the FMU lacks.
    let missing: Vec<&str> = ACCELERATIONS
        .iter()
        .chain(&DISPLACEMENTS)
        .copied()
        .filter(|n| !rep.traces.names.iter().any(|m| m == n))
        .collect();
    if !missing.is_empty() {
        writeln!(
            md,
            "The FMU has no output {}, so the figures and tables leave them out.\n",
            missing.join(", ")
        )
        .unwrap();
    }
    Ok(files)
}
