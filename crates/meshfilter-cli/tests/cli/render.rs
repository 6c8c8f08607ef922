//! `meshfilter render`: framing, options, errors.

use crate::common::*;

#[test]
fn render_frames_every_model() {
    let dir = tempfile::tempdir().unwrap();
    for name in meshfilter_testkit::models() {
        let src = meshfilter_testkit::mesh_path(&name);
        let out = dir.path().join("m.png");
        let o = meshfilter(&[
            "render",
            src.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "160x184",
            "--force",
        ]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let (w, h, px) = read_png(&out);
        assert_eq!((w, h), (160, 184));
        // Below the title: the mesh covers a reasonable part and its
        // bounding box spans most of the panel in one direction.
        let (mut n, mut bbox) = (0usize, [w, h, 0, 0]);
        for y in 24..h {
            for x in 0..w {
                let p = &px[3 * (y * w + x)..3 * (y * w + x) + 3];
                if p != [255, 255, 255] {
                    n += 1;
                    bbox = [
                        bbox[0].min(x),
                        bbox[1].min(y),
                        bbox[2].max(x),
                        bbox[3].max(y),
                    ];
                }
            }
        }
        let cover = n as f64 / (w * (h - 24)) as f64;
        let span = ((bbox[2] - bbox[0]) as f64 / w as f64)
            .max((bbox[3] - bbox[1]) as f64 / (h - 24) as f64);
        assert!(cover > 0.08, "{name}: covers {cover:.3}");
        assert!(span > 0.8 && span <= 1.0, "{name}: spans {span:.3}");
    }
}

#[test]
fn render_options_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let a = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Noisy.obj");
    let b = meshfilter_testkit::mesh_path("denoising/Fandisk0.3/Original.obj");
    let out = dir.path().join("x.png");
    let o = meshfilter(&[
        "render",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--titles",
        "noisy,truth",
        "--color-by",
        "error",
        "--truth",
        b.to_str().unwrap(),
        "--view",
        "side",
        "--edges",
        "--crease-angle",
        "40",
        "--fix-faces",
        "boundary",
        "--size",
        "200x150",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (w, h, _) = read_png(&out);
    assert_eq!((w, h), (400, 150 + 40), "two panels and a colour bar");
    for (args, expected) in [
        (vec!["--size", "10x10"], "--size"),
        (vec!["--titles", "one"], "titles"),
        (vec!["--color-by", "error"], "--truth"),
    ] {
        let mut all = vec![
            "render",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--force",
        ];
        all.extend_from_slice(&args);
        let o = meshfilter(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    let o = meshfilter(&[
        "render",
        a.to_str().unwrap(),
        "-o",
        dir.path().join("x.jpg").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}
