//! OpenEXR images: linear f32 RGB, with the render's provenance in text attributes of
//! the header (`sss.scene`, `sss.method`, `sss.seed`, `sss.spp`, …), written and read
//! with the `exr` crate (pure Rust).

use std::path::Path;

use super::OutputError;

use ::exr::meta::attribute::{AttributeValue, Text};
use ::exr::prelude::{
    read_first_rgba_layer_from_file, Encoding, Image, Layer, LayerAttributes, SpecificChannels,
    Vec2, WritableImage,
};

use super::image::RgbImage;

/// Writes `image` as a linear f32 RGB EXR (ZIP-compressed, lossless) with the text
/// attributes `attributes` (name, value) in its header, in that order, creating the
/// directory. The bytes depend on the arguments only (see `order_attributes`); the file
/// is written atomically ([`super::write_atomic`]).
///
/// # Errors
/// A one-line message naming the file.
pub fn write_exr(
    path: &Path,
    image: &RgbImage,
    attributes: &[(String, String)],
) -> Result<(), OutputError> {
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
    let mut bytes = std::io::Cursor::new(Vec::new());
    exr_image
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| OutputError::Write(format!("cannot write {}: {e}", path.display())))?;
    let mut bytes = bytes.into_inner();
    order_attributes(&mut bytes, attributes);
    super::write_atomic(path, &bytes)
}

/// Puts the header attributes named in `attributes` in that order, in place.
///
/// The `exr` crate keeps custom attributes in a `HashMap` and writes them in its
/// (randomly seeded) iteration order, so the same image would give other bytes on every
/// run. OpenEXR attributes may come in any order; reordering them within the header keeps
/// its length, so the offset table (absolute file offsets) stays valid. Makes
/// [`write_exr`] a function of its arguments, byte for byte (the merge of a sharded
/// render writes the bytes the unsharded render writes). A header it cannot walk (not a
/// single-part scan-line file) is left as it is.
fn order_attributes(bytes: &mut [u8], attributes: &[(String, String)]) {
    // Magic (4 bytes), version and flags (4), then `name\0 type\0 size:i32 value` records
    // up to an empty name.
    let mut at = 8;
    let mut records: Vec<(usize, usize, Option<usize>)> = Vec::new();
    let end = loop {
        let Some(&first) = bytes.get(at) else { return };
        if first == 0 {
            break at;
        }
        let start = at;
        let nul = |from: usize| bytes.get(from..)?.iter().position(|&b| b == 0);
        let Some(name_len) = nul(at) else { return };
        let name = &bytes[at..at + name_len];
        at += name_len + 1;
        let Some(type_len) = nul(at) else { return };
        at += type_len + 1;
        let Some(size) = bytes.get(at..at + 4) else {
            return;
        };
        let Ok(size) = usize::try_from(i32::from_le_bytes([size[0], size[1], size[2], size[3]]))
        else {
            return;
        };
        at += 4 + size;
        if at > bytes.len() {
            return;
        }
        let rank = attributes.iter().position(|(n, _)| n.as_bytes() == name);
        records.push((start, at, rank));
    };
    let mut custom: Vec<&(usize, usize, Option<usize>)> =
        records.iter().filter(|r| r.2.is_some()).collect();
    custom.sort_by_key(|r| r.2);
    let mut custom = custom.into_iter();
    let mut header = Vec::with_capacity(end - 8);
    for r in &records {
        let (s, e, _) = if r.2.is_some() {
            *custom.next().unwrap_or(r)
        } else {
            *r
        };
        header.extend_from_slice(&bytes[s..e]);
    }
    if header.len() == end - 8 {
        bytes[8..end].copy_from_slice(&header);
    }
}

/// Reads the first RGB(A) layer of an EXR as linear f32 RGB, with its custom text
/// attributes (sorted by name).
///
/// # Errors
/// A one-line message naming the file (missing, not an EXR, no RGB channels).
pub fn read_exr(path: &Path) -> Result<(RgbImage, Vec<(String, String)>), OutputError> {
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
    .map_err(|e| {
        OutputError::Read(format!(
            "cannot read {} as an EXR image: {e}",
            path.display()
        ))
    })?;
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

    #[test]
    fn the_same_image_gives_the_same_bytes() {
        // Without `order_attributes` the custom attributes come in a new hash order on
        // almost every write.
        let dir = std::env::temp_dir().join(format!("sss-exr-bytes-{}", std::process::id()));
        let image = RgbImage::new(3, 2, vec![[0.25, 1.0, 3.0]; 6]);
        let attrs: Vec<(String, String)> = (0..8)
            .map(|i| (format!("sss.key{i}"), format!("value {i}")))
            .collect();
        let first = dir.join("0.exr");
        write_exr(&first, &image, &attrs).unwrap();
        let bytes = std::fs::read(&first).unwrap();
        for k in 1..8 {
            let path = dir.join(format!("{k}.exr"));
            write_exr(&path, &image, &attrs).unwrap();
            assert_eq!(std::fs::read(&path).unwrap(), bytes, "write {k}");
        }
        let (back, read) = read_exr(&first).unwrap();
        assert_eq!(back, image);
        assert_eq!(read, attrs);
        let _ = std::fs::remove_dir_all(dir);
    }
}
