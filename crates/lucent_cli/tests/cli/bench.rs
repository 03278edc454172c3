//! `lucent bench scale | accuracy | transparency | gameplay | shadows | text`: tables, CSV, plots and bad
//! flags.

use super::{gpu_backends, lucent, lucent_ok, scratch};

#[test]
fn bench_scale_prints_a_table_and_writes_csv() {
    let dir = scratch("bench-scale");
    for backend in gpu_backends() {
        let (stdout, _) = lucent_ok(
            &[
                "bench",
                "scale",
                "--entities",
                "100,300",
                "--frames",
                "2",
                "--csv",
                "scale.csv",
                "--backend",
                &backend,
            ],
            &dir,
            &backend,
        );
        let rows: Vec<&str> = stdout
            .lines()
            .filter(|l| l.starts_with("| 100 |") || l.starts_with("| 300 |"))
            .collect();
        assert_eq!(rows.len(), 4, "{backend}: 2 sizes × 2 counts:\n{stdout}");
        let csv = std::fs::read_to_string(dir.join("scale.csv")).expect("csv");
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 5, "{backend}: {csv}");
        let columns = lines[0].split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == columns));
    }
    // The quick run of the issue (timed by hand: a few seconds here), on one backend.
    let backend = &gpu_backends()[0];
    let (stdout, _) = lucent_ok(
        &["bench", "scale", "--quick", "--backend", backend],
        &dir,
        backend,
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("| 1")).count(),
        4,
        "{stdout}"
    );
    let out = lucent(&["bench", "scale", "--csv", "scale.txt"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let out = lucent(&["bench", "scale", "--entities", "0"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_accuracy_quick_writes_table_csv_plot_and_conclusions() {
    let dir = scratch("bench-accuracy");
    for backend in gpu_backends() {
        let (stdout, _) = lucent_ok(
            &[
                "bench",
                "accuracy",
                "--quick",
                "--csv",
                "accuracy.csv",
                "--plot",
                "accuracy.png",
                "--backend",
                &backend,
            ],
            &dir,
            &backend,
        );
        // 3 scenes × 4 tessellations × 3 shading models at 256².
        let rows = stdout.lines().filter(|l| l.contains("| 256² |")).count();
        assert_eq!(rows, 36, "{backend}:\n{stdout}");
        let sentences = stdout
            .lines()
            .filter(|l| l.contains("mean error ≤"))
            .count();
        assert_eq!(
            sentences, 6,
            "{backend}: two targets × three scenes:\n{stdout}"
        );
        let csv = std::fs::read_to_string(dir.join("accuracy.csv")).expect("csv");
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (scene, shading, t, mean) = (
            column("scene"),
            column("shading"),
            column("tessellation"),
            column("mean_error_255"),
        );
        let mut phong: Vec<(u32, f64)> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[scene] == "sphere" && f[shading] == "phong")
            .map(|f| (f[t].parse().unwrap(), f[mean].parse().unwrap()))
            .collect();
        phong.sort_by_key(|p| p.0);
        assert_eq!(phong.len(), 4, "{backend}: {csv}");
        // The lecture's claim, measured: Phong's error falls with every refinement.
        for pair in phong.windows(2) {
            assert!(pair[1].1 < pair[0].1, "{backend}: Phong error {phong:?}");
        }
        let plot = image::open(dir.join("accuracy.png")).expect("the plot is a PNG");
        assert!(plot.width() >= 1000 && plot.height() >= 400);
    }
    let out = lucent(&["bench", "accuracy", "--plot", "plot.jpg"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_transparency_quick_measures_every_mode_against_the_exact_answer() {
    let dir = scratch("bench-transparency");
    for backend in gpu_backends() {
        let (stdout, _) = lucent_ok(
            &[
                "bench",
                "transparency",
                "--quick",
                "--csv",
                "transparency.csv",
                "--plot",
                "transparency.png",
                "--backend",
                &backend,
            ],
            &dir,
            &backend,
        );
        // 5 scenes × 6 modes at 128².
        let rows: Vec<&str> = stdout.lines().filter(|l| l.contains("| 128² |")).collect();
        assert_eq!(rows.len(), 30, "{backend}:\n{stdout}");
        let csv = std::fs::read_to_string(dir.join("transparency.csv")).expect("csv");
        assert_eq!(csv.lines().count(), 31, "{backend}: header + 30 rows");
        let plot = image::open(dir.join("transparency.png")).expect("a PNG plot");
        assert!(
            plot.width() > 1000,
            "{backend}: plot {}×{}",
            plot.width(),
            plot.height()
        );
        // The share within 2/255 of the exact answer, by scene and mode.
        let within = |scene: &str, mode: &str| -> f64 {
            csv.lines()
                .find(|l| l.starts_with(&format!("{scene},{mode},")))
                .and_then(|l| l.rsplit(',').next())
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("{backend}: no {scene} {mode} row:\n{csv}"))
        };
        // Non-intersecting panes: sorting is exact, the spawn order is not.
        assert!(within("panes", "SortedBackToFront") >= 0.999, "{csv}");
        assert!(within("panes", "Unsorted") < 0.9, "{csv}");
        // The concave sheet: the per-triangle sort and enough peeled layers are exact.
        assert!(within("concave", "SortedTriangles") >= 0.999, "{csv}");
        assert!(within("concave", "DepthPeeling(6)") >= 0.999, "{csv}");
        assert!(within("concave", "SortedBackToFront") < 0.99, "{csv}");
        // Intersecting planes: only peeling gets (nearly) every pixel right; two layers
        // are not enough where more overlap.
        assert!(within("crossed", "DepthPeeling(6)") >= 0.999, "{csv}");
        assert!(within("crossed", "SortedBackToFront") < 0.9, "{csv}");
    }
}

#[test]
fn bench_gameplay_prints_its_ray_cast_and_churn_tables() {
    let dir = scratch("bench-gameplay");
    for backend in gpu_backends() {
        let args = [
            "bench",
            "gameplay",
            "--quick",
            "--rays",
            "300",
            "--alive",
            "400",
            "--churn",
            "40",
            "--backend",
            &backend,
        ];
        let (stdout, _) = lucent_ok(&args, &dir, &backend);
        let casts = stdout
            .lines()
            .filter(|l| l.starts_with("| 1000 | 300 |") || l.starts_with("| 10000 | 300 |"));
        assert_eq!(casts.count(), 2, "{backend}:\n{stdout}");
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with("| 400 | 40 + 40 | 10 | orbiting |")),
            "{stdout}"
        );
    }
    for bad in [&["--alive", "0"][..], &["--alive", "10", "--churn", "20"]] {
        let mut args = vec!["bench", "gameplay", "--rays", "0"];
        args.extend_from_slice(bad);
        let out = lucent(&args, &dir);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_shadows_quick_measures_maps_against_the_exact_answer() {
    let dir = scratch("bench-shadows");
    for backend in gpu_backends() {
        let args = [
            "bench",
            "shadows",
            "--quick",
            "--csv",
            "s.csv",
            "--plot",
            "s.png",
            "--backend",
            &backend,
        ];
        let (stdout, _) = lucent_ok(&args, &dir, &backend);
        assert!(
            stdout.contains("| cube contact | 1024 | pcf3 | 2 |"),
            "{stdout}"
        );
        let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
        // scene, resolution, filter, cascades, frame ms, gpu timed, shadow ms, acne,
        // leaks, band, mean error, contact gap.
        let rows: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert_eq!(rows.len(), 8, "{csv}");
        for row in &rows {
            // No acne or leaks outside the band with the automatic bias.
            assert_eq!((row[7], row[8]), ("0.000", "0.000"), "{backend}: {row:?}");
        }
        // Finer maps: a narrower band and a smaller error, for every scene.
        for pair in rows.chunks(2) {
            let value = |row: &[&str], k: usize| row[k].parse::<f64>().unwrap();
            assert!(value(&pair[1], 9) <= value(&pair[0], 9), "{pair:?}");
            assert!(value(&pair[1], 10) <= value(&pair[0], 10), "{pair:?}");
        }
        // The cube meets its shadow within a pixel at the default 1024 texels, within
        // two at 256 (BENCHMARKS.md).
        for (resolution, most) in [("256", 2), ("1024", 1)] {
            let row = rows
                .iter()
                .find(|r| r[0] == "cube contact" && r[1] == resolution)
                .unwrap();
            let gap = row[11].parse::<u32>().unwrap();
            assert!(gap <= most, "{backend}: contact gap {gap} at {resolution}");
        }
        assert!(dir.join("s.png").exists());
    }
    let out = lucent(&["bench", "shadows", "--plot", "s.jpg"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_text_quick_measures_labels_changing_and_still() {
    let dir = scratch("bench-text");
    for backend in gpu_backends() {
        let args = ["bench", "text", "--quick", "--backend", &backend];
        let (stdout, _) = lucent_ok(&args, &dir, &backend);
        let row = |changing: &str| {
            stdout
                .lines()
                .find(|l| l.starts_with(&format!("| 100 | {changing} |")))
                .unwrap_or_else(|| panic!("no {changing} row in {stdout}"))
                .split('|')
                .map(|c| c.trim().to_owned())
                .collect::<Vec<_>>()
        };
        let (changing, still) = (row("every frame"), row("never"));
        // Cells after the leading empty one: labels, changing, wall, CPU, GPU, bytes,
        // glyphs, quads.
        assert_eq!(
            still[6], "0",
            "{backend}: a still layer uploads nothing: {stdout}"
        );
        assert!(changing[6].parse::<u64>().unwrap() > 0, "{stdout}");
        assert_eq!(changing[8], still[8], "the same quads");
    }
    let out = lucent(&["bench", "text", "--labels", "0"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
