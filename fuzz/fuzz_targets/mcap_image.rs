//! Any bytes as a ROS 2 image message (`sensor_msgs/msg/Image` or `CompressedImage`, CDR) and
//! as an MCAP file whose messages are decoded by their schema name: either a typed error, or a
//! frame whose view is valid and whose every row can be read.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oxycut_mcap::image_msg::{decode_image, DecodedImage, ImageKind};

fn check(kind: ImageKind, data: &[u8], out: &mut DecodedImage) {
    if decode_image(kind, data, out).is_ok() {
        let view = out.view().expect("a decoded image is a valid frame");
        for plane in 0..view.format().plane_count() {
            for y in 0..view.height() {
                std::hint::black_box(view.plane_row(plane, y));
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut out = DecodedImage::default();
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let kind = if selector & 1 == 0 {
        ImageKind::Raw
    } else {
        ImageKind::Compressed
    };
    check(kind, rest, &mut out);
    let options = mcap::sans_io::LinearReaderOptions::default().with_record_length_limit(1 << 24);
    for message in mcap::io::MessageReader::new_with_options(data, options).take(64) {
        let Ok(message) = message else { break };
        let kind = message
            .channel
            .schema
            .as_ref()
            .and_then(|s| ImageKind::from_schema(&s.name));
        if let Some(kind) = kind {
            check(kind, &message.data, &mut out);
        }
    }
});
