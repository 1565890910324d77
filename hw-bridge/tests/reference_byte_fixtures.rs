//! Decoding byte strings written out by hand from aibo-ers7.md §2 (not produced by our encoders),
//! and encoding to exactly those bytes.

use hw_bridge::codec::{
    CameraMessage, ChannelPayload, ControllerCommand, Decode, EStopCommand, EStopState, Encode,
    HeadRecord, LoadSaveString, WORLD_STATE_BYTES, WalkRecord, WorldState,
};

#[test]
fn walk_records_match_the_reference_examples() {
    // "walk forward at half speed" = 66 00 00 00 3F; "turn right at a quarter" = 72 00 00 80 BE;
    // stop = f 0, s 0, r 0 (§2.4).
    let fixtures: [(&[u8], WalkRecord); 5] = [
        (&[0x66, 0x00, 0x00, 0x00, 0x3F], WalkRecord::Forward(0.5)),
        (&[0x72, 0x00, 0x00, 0x80, 0xBE], WalkRecord::Rotate(-0.25)),
        (&[0x66, 0x00, 0x00, 0x00, 0x00], WalkRecord::Forward(0.0)),
        (&[0x73, 0x00, 0x00, 0x00, 0x00], WalkRecord::Strafe(0.0)),
        (&[0x72, 0x00, 0x00, 0x00, 0x00], WalkRecord::Rotate(0.0)),
    ];
    for (bytes, record) in fixtures {
        assert_eq!(WalkRecord::decode_complete(bytes).unwrap(), (record, 5));
        assert_eq!(record.to_bytes().unwrap(), bytes);
    }
}

#[test]
fn head_records_use_t_p_and_r_for_nod() {
    // pan fully left = 'p' + 1.0f32 (00 00 80 3F); nod up = 'r' + 1.0; tilt down = 't' + -1.0.
    let fixtures: [(&[u8], HeadRecord); 3] = [
        (&[0x70, 0x00, 0x00, 0x80, 0x3F], HeadRecord::Pan(1.0)),
        (&[0x72, 0x00, 0x00, 0x80, 0x3F], HeadRecord::Nod(1.0)),
        (&[0x74, 0x00, 0x00, 0x80, 0xBF], HeadRecord::Tilt(-1.0)),
    ];
    for (bytes, record) in fixtures {
        assert_eq!(HeadRecord::decode_complete(bytes).unwrap(), (record, 5));
        assert_eq!(record.to_bytes().unwrap(), bytes);
    }
}

#[test]
fn loadsave_tekkotsu_image_is_the_documented_eighteen_bytes() {
    let bytes: &[u8] = b"\x0D\x00\x00\x00TekkotsuImage\x00";
    assert_eq!(bytes.len(), 18);
    assert_eq!(
        LoadSaveString::decode_complete(bytes).unwrap(),
        (LoadSaveString(b"TekkotsuImage".to_vec()), 18)
    );
}

#[test]
fn text_lines_are_the_documented_words() {
    assert_eq!(EStopCommand::Start.to_bytes().unwrap(), b"start\n");
    assert_eq!(EStopCommand::Stop.to_bytes().unwrap(), b"stop\n");
    assert_eq!(
        EStopState::decode_complete(b"on\n").unwrap(),
        (EStopState::On, 3)
    );
    assert_eq!(
        ControllerCommand::decode_complete(b"!select \"World State Serializer\"\n").unwrap(),
        (
            ControllerCommand::Select("World State Serializer".into()),
            33
        )
    );
    assert_eq!(
        ControllerCommand::decode_complete(b"!set vision.rawcam.transport=TCP\n")
            .unwrap()
            .0,
        ControllerCommand::set("vision.rawcam.transport", "TCP")
    );
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_f32s(out: &mut Vec<u8>, values: impl IntoIterator<Item = f32>) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

#[test]
fn a_world_state_record_built_field_by_field_decodes_at_the_documented_offsets() {
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"ERS-7\0");
    assert_eq!(bytes.len(), 6);
    put_u32(&mut bytes, 123_456); // timestamp
    put_u32(&mut bytes, 789); // frame
    assert_eq!(bytes.len(), 14);
    put_u32(&mut bytes, 47);
    put_f32s(&mut bytes, (0..47).map(|i| i as f32 * 0.01)); // outputs
    assert_eq!(bytes.len(), 206);
    put_u32(&mut bytes, 11);
    put_f32s(
        &mut bytes,
        [
            420.0, 1100.0, 250.0, 1.5, -0.25, -9.75, 0.9, 35.0, 2100.0, 8.1, -250.0,
        ],
    );
    assert_eq!(bytes.len(), 254);
    put_u32(&mut bytes, 10);
    put_f32s(&mut bytes, (0..10).map(|i| if i < 4 { 1.0 } else { 0.0 }));
    assert_eq!(bytes.len(), 298);
    put_u32(&mut bytes, 18);
    put_f32s(&mut bytes, (0..18).map(|i| -0.05 * i as f32));
    assert_eq!(bytes.len(), WORLD_STATE_BYTES);

    let (ws, used) = WorldState::decode_complete(&bytes).unwrap();
    assert_eq!(used, 374);
    assert_eq!(ws.timestamp_ms, 123_456);
    assert_eq!(ws.frame, 789);
    assert_eq!(ws.head_angles_rad(), (0.12, 0.13, 0.14));
    assert_eq!(ws.ir_mm(), (420.0, 1100.0, 250.0));
    assert_eq!(ws.accel_m_per_s2(), [1.5, -0.25, -9.75]);
    assert_eq!(ws.buttons[3], 1.0);
    assert_eq!(ws.pid_duties[17], -0.05 * 17.0);
    assert_eq!(ws.to_bytes().unwrap(), bytes);
}

#[test]
fn a_world_state_with_a_wrong_count_names_the_field_and_offset() {
    let mut bytes = WorldState::default().to_bytes().unwrap();
    bytes[206] = 12; // NumSensors
    let err = WorldState::decode(&bytes).unwrap_err().to_string();
    assert!(err.contains("NumSensors"), "{err}");
    assert!(err.contains("byte 206"), "{err}");
}

#[test]
fn a_raw_grey_camera_frame_built_by_hand_decodes() {
    // TekkotsuImage, encoding 1 (single channel), compression 0, 4×2, t = 1000 ms, frame 7,
    // one FbkImage block: 4×2, layer 4, channel 0, "RawImage", 8 pixel bytes.
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"\x0D\x00\x00\x00TekkotsuImage\x00");
    for v in [1u32, 0, 4, 2, 1000, 7] {
        put_u32(&mut bytes, v);
    }
    bytes.extend_from_slice(b"\x08\x00\x00\x00FbkImage\x00");
    for v in [4u32, 2, 4, 0] {
        put_u32(&mut bytes, v);
    }
    bytes.extend_from_slice(b"\x08\x00\x00\x00RawImage\x00");
    bytes.extend_from_slice(&[10, 20, 30, 40, 50, 60, 70, 80]);

    let (msg, used) = CameraMessage::decode_complete(&bytes).unwrap();
    assert_eq!(used, bytes.len());
    let CameraMessage::Image(image) = msg else {
        panic!("not an image")
    };
    assert_eq!((image.width, image.height, image.frame), (4, 2, 7));
    assert_eq!(image.timestamp_ms, 1000);
    let y = image.luminance_block().unwrap();
    assert_eq!(y.layer, 4);
    assert_eq!(
        y.payload,
        ChannelPayload::Raw(vec![10, 20, 30, 40, 50, 60, 70, 80])
    );
    assert_eq!(CameraMessage::Image(image).to_bytes().unwrap(), bytes);
}

#[test]
fn a_default_jpeg_packet_has_89_header_bytes() {
    // encoding 0 (colour), compression 1 (jpeg), 104×80, one JPEGColor block (§2.8: 18+24+13+16+14+4).
    let jpeg = [0xFF, 0xD8, 0xFF, 0xD9];
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"\x0D\x00\x00\x00TekkotsuImage\x00");
    for v in [0u32, 1, 104, 80, 2000, 60] {
        put_u32(&mut bytes, v);
    }
    bytes.extend_from_slice(b"\x08\x00\x00\x00FbkImage\x00");
    for v in [104u32, 80, 3, 0] {
        put_u32(&mut bytes, v);
    }
    bytes.extend_from_slice(b"\x09\x00\x00\x00JPEGColor\x00");
    put_u32(&mut bytes, jpeg.len() as u32);
    assert_eq!(bytes.len(), 89);
    bytes.extend_from_slice(&jpeg);
    let (msg, _) = CameraMessage::decode_complete(&bytes).unwrap();
    let CameraMessage::Image(image) = msg else {
        panic!("not an image")
    };
    assert_eq!(
        image.blocks[0].payload,
        ChannelPayload::JpegColor(jpeg.to_vec())
    );
}

#[test]
fn close_connection_decodes_from_its_bytes() {
    let bytes = b"\x0F\x00\x00\x00CloseConnection\x00";
    assert_eq!(
        CameraMessage::decode_complete(bytes).unwrap(),
        (CameraMessage::CloseConnection, 20)
    );
}

#[test]
fn a_bad_magic_string_is_an_error_naming_what_came() {
    let bytes = b"\x0D\x00\x00\x00TekkotsuImagf\x00";
    let err = CameraMessage::decode(bytes).unwrap_err().to_string();
    assert!(err.contains("bad magic"), "{err}");
    assert!(err.contains("TekkotsuImagf"), "{err}");
}
