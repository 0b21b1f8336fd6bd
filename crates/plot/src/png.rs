//! PNG bytes of the rasterized figure, written by the maintained `png` crate (8-bit RGB,
//! adaptive per-row filters, default compression).

use super::PlotError;

/// PNG file bytes of an 8-bit RGB image (`rgb.len() == width * height * 3`, rows top down).
pub(crate) fn encode_rgb(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_filter(png::Filter::Adaptive);
    let encoded = encoder
        .write_header()
        .and_then(|mut w| w.write_image_data(rgb).and_then(|()| w.finish()));
    encoded.map_err(|e| PlotError::Encode {
        width,
        height,
        reason: e.to_string(),
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trips_through_the_decoder() {
        // A 3×2 image of distinct pixels decodes to the same bytes.
        let rgb: Vec<u8> = (0..18).map(|v| (v * 13) as u8).collect();
        let bytes = super::encode_rgb(3, 2, &rgb).expect("encode");
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .expect("header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("frame");
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(&buf[..info.buffer_size()], &rgb[..]);
    }
}
