//! OpenEXR images: linear f32 RGB, with the render's provenance in text attributes of
//! the header (`sss.scene`, `sss.method`, `sss.seed`, `sss.spp`, …), written and read
//! with the `exr` crate (pure Rust).

use std::path::Path;

use ::exr::meta::attribute::{AttributeValue, Text};
use ::exr::prelude::{
    read_first_rgba_layer_from_file, Encoding, Image, Layer, LayerAttributes, SpecificChannels,
    Vec2, WritableImage,
};

use super::image::RgbImage;

/// Writes `image` as a linear f32 RGB EXR (ZIP-compressed, lossless) with the text
/// attributes `attributes` (name, value) in its header, creating the directory.
///
/// # Errors
/// A one-line message naming the file.
pub fn write_exr(
    path: &Path,
    image: &RgbImage,
    attributes: &[(String, String)],
) -> Result<(), String> {
    super::create_parent(path)?;
    let width = image.width as usize;
    let pixels = &image.pixels;
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let [r, g, b] = pixels[p.y() * width + p.x()];
        (r, g, b)
    });
    let mut layer_attributes = LayerAttributes::named("");
    layer_attributes.software_name = Some(Text::from("sss (sss-harness)"));
    let layer = Layer::new(
        (width, image.height as usize),
        layer_attributes,
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    let mut exr_image = Image::from_layer(layer);
    for (name, value) in attributes {
        exr_image.attributes.other.insert(
            Text::from(name.as_str()),
            AttributeValue::Text(Text::from(value.as_str())),
        );
    }
    exr_image
        .write()
        .to_file(path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Reads the first RGB(A) layer of an EXR as linear f32 RGB, with its custom text
/// attributes (sorted by name).
///
/// # Errors
/// A one-line message naming the file (missing, not an EXR, no RGB channels).
pub fn read_exr(path: &Path) -> Result<(RgbImage, Vec<(String, String)>), String> {
    struct Pixels {
        width: usize,
        data: Vec<[f32; 3]>,
    }
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| Pixels {
            width: resolution.width(),
            data: vec![[0.0; 3]; resolution.width() * resolution.height()],
        },
        |pixels: &mut Pixels, p: Vec2<usize>, (r, g, b, _a): (f32, f32, f32, f32)| {
            let w = pixels.width;
            pixels.data[p.y() * w + p.x()] = [r, g, b];
        },
    )
    .map_err(|e| format!("cannot read {} as an EXR image: {e}", path.display()))?;
    let size = image.layer_data.size;
    // A single-layer file has one header; the crate may file custom attributes with the
    // image or with the layer, so both are read.
    let mut attributes: Vec<(String, String)> = image
        .attributes
        .other
        .iter()
        .chain(image.layer_data.attributes.other.iter())
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((k.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    attributes.sort();
    Ok((
        RgbImage::new(
            size.width() as u32,
            size.height() as u32,
            image.layer_data.channel_data.pixels.data,
        ),
        attributes,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_round_trips_pixels_and_attributes() {
        let dir = std::env::temp_dir().join(format!("sss-exr-{}", std::process::id()));
        let path = dir.join("t.exr");
        let pixels: Vec<[f32; 3]> = (0..12).map(|i| [i as f32, 0.5, 1e-3 * i as f32]).collect();
        let image = RgbImage::new(4, 3, pixels);
        write_exr(&path, &image, &[("sss.method".into(), "mc".into())]).unwrap();
        let (back, attrs) = read_exr(&path).unwrap();
        assert_eq!(back, image);
        assert!(attrs.contains(&("sss.method".to_string(), "mc".to_string())));
        let _ = std::fs::remove_dir_all(dir);
    }
}
