//! `ao-metrics A B [--size WxH] [--error-map OUT.png] [--json]`: compares AO image A (under
//! test) with B (reference) and prints every metric of `ao_metrics`, one per line.
//! PNG files (8 or 16 bit grey) are read as images; other files as raw little-endian `f32`,
//! which needs `--size`.

use std::process::ExitCode;

use ao_metrics::{AoImage, compare, write_error_map};

const USAGE: &str = "usage: ao-metrics A B [--size WxH] [--error-map OUT.png] [--json]";

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("ao-metrics: {message}\n{USAGE}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Vec<String>) -> Result<(), String> {
    let mut files = Vec::new();
    let mut size = None;
    let mut error_map = None;
    let mut json = false;
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--size" => size = Some(parse_size(&args.next().ok_or("--size needs WxH")?)?),
            "--error-map" => error_map = Some(args.next().ok_or("--error-map needs a path")?),
            "--json" => json = true,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            _ => files.push(arg),
        }
    }
    let [a, b] = <[String; 2]>::try_from(files).map_err(|_| "expected two image files")?;
    let (a, b) = (read(&a, size)?, read(&b, size)?);
    let metrics = compare(&a, &b).map_err(|e| e.to_string())?;
    if let Some(path) = error_map {
        write_error_map(&a, &b, 0.25, &path).map_err(|e| format!("{path}: {e}"))?;
    }
    if json {
        let fields: Vec<String> = metrics
            .named()
            .iter()
            .map(|(name, value)| format!("\"{name}\": {}", json_number(*value)))
            .collect();
        println!("{{{}}}", fields.join(", "));
    } else {
        for (name, value) in metrics.named() {
            println!("{name} {value}");
        }
    }
    Ok(())
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or("size must look like 640x360")?;
    let parse = |v: &str| v.parse::<u32>().map_err(|_| format!("bad size {text}"));
    Ok((parse(w)?, parse(h)?))
}

fn read(path: &str, size: Option<(u32, u32)>) -> Result<AoImage, String> {
    let image = if path.to_ascii_lowercase().ends_with(".png") {
        AoImage::read_png(path)
    } else {
        let (w, h) = size.ok_or_else(|| format!("{path}: raw f32 input needs --size WxH"))?;
        AoImage::read_raw_f32(path, w, h)
    };
    image.map_err(|e| format!("{path}: {e}"))
}

/// JSON has no infinity: identical images' PSNR is written as null.
fn json_number(value: f64) -> String {
    if value.is_finite() {
        value.to_string()
    } else {
        "null".into()
    }
}
