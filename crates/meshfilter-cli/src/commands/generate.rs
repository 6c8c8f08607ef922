//! `meshfilter generate`: writes one of the built-in shapes.

use crate::args::{GenerateArgs, Shape};
use crate::ui::{protect_inputs, save, usage, Ui};
use anyhow::Result;
use meshfilter::shapes;

pub fn run(_ui: &Ui, a: GenerateArgs) -> Result<()> {
    let n = a.resolution;
    let (lo, hi) = match a.shape {
        Shape::Torus => (6, 20_000),
        Shape::Grid => (2, 20_000),
        Shape::Icosphere => (0, 9),
        Shape::Cube => (0, usize::MAX),
    };
    if n < lo || n > hi {
        return Err(usage(format!(
            "--resolution {n} is out of range for this shape (expected {lo}..={hi})"
        )));
    }
    protect_inputs(&a.output, &[], a.out.force)?;
    let options = super::job::write_options(&a.out)?;
    super::job::require_known_format(&a.output, &options)?;
    let mesh = match a.shape {
        Shape::Torus => shapes::torus(n, n / 2),
        Shape::Grid => shapes::grid(n, n),
        Shape::Icosphere => shapes::icosphere(n as u32),
        Shape::Cube => shapes::cube(),
    };
    save(&a.output, &mesh, &options)
}
