//! The files of a command: input, output and how to read and write them.

use clap::Args;
use std::path::PathBuf;

/// The files of a command that reads one mesh and writes one: the input,
/// the output and how to read and write them.
#[derive(Debug, Args)]
#[command(next_help_heading = "Files")]
pub struct FileArgs {
    /// The mesh to read (OBJ, PLY, OFF, STL, glTF by extension; - reads standard input, with
    /// --input-format).
    pub input: PathBuf,
    /// Where to write the result (format from the extension). Written atomically; never the
    /// input unless --force is given.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}

/// Input file options shared by commands that read a mesh.
#[derive(Debug, Clone, Args)]
pub struct InputFormat {
    /// Read the input as this format instead of guessing from its extension
    /// (obj, ply, off, stl, gltf, glb).
    #[arg(long = "input-format", value_name = "FMT")]
    pub input_format: Option<String>,
}

/// Output options shared by commands that write a mesh.
#[derive(Debug, Clone, Args)]
pub struct OutputOptions {
    /// Write the output as this format instead of taking it from its extension.
    #[arg(long = "output-format", value_name = "FMT")]
    pub output_format: Option<String>,
    /// Write text (PLY, STL).
    #[arg(long, conflicts_with = "binary")]
    pub ascii: bool,
    /// Write binary (PLY, STL; the default for those formats).
    #[arg(long)]
    pub binary: bool,
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
}

/// The files of `denoise`: as [`FileArgs`], the output optional with `--plan`.
#[derive(Debug, Args)]
#[command(next_help_heading = "Files")]
pub struct PlannedFileArgs {
    /// The mesh to read (OBJ, PLY, OFF, STL, glTF by extension; - reads standard input, with
    /// --input-format).
    pub input: PathBuf,
    /// Where to write the result (format from the extension). Written atomically; never the
    /// input unless --force is given.
    #[arg(short, long, required_unless_present = "plan")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub input_format: InputFormat,
    #[command(flatten)]
    pub out: OutputOptions,
}

impl PlannedFileArgs {
    /// As [`FileArgs`]; with `--plan` and no `-o`, the output is empty (nothing is written).
    pub fn files(&self) -> FileArgs {
        FileArgs {
            input: self.input.clone(),
            output: self.output.clone().unwrap_or_default(),
            input_format: self.input_format.clone(),
            out: self.out.clone(),
        }
    }
}
