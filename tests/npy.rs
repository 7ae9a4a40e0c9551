//! io::npy and io::pickle against the fixtures `tests/data/npy/make_fixtures.py` wrote
//! with numpy: every value is compared with what numpy put in (`expected.json`), every
//! hostile file gives its error, and random or mutated bytes never panic.
use std::path::PathBuf;

use pgsel_core::io::npy::{read_npy, read_npy_entry, read_npz, NdArray, NpyError, NpzEntry};
use pgsel_core::io::pickle::{unpickle, PyValue};
use proptest::prelude::*;
use serde_json::Value as Json;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/npy")
}

fn bytes(name: &str) -> Vec<u8> {
    std::fs::read(dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn expected() -> serde_json::Map<String, Json> {
    let text = std::fs::read_to_string(dir().join("expected.json")).expect("expected.json");
    match serde_json::from_str(&text).expect("expected.json parses") {
        Json::Object(map) => map,
        _ => panic!("expected.json is not an object"),
    }
}

/// Floats equal to within JSON's decimal round trip.
fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

fn check_array(got: &NdArray, want: &Json, at: &str) {
    let shape: Vec<usize> = want["shape"]
        .as_array()
        .expect("shape")
        .iter()
        .map(|d| d.as_u64().expect("dim") as usize)
        .collect();
    assert_eq!(got.shape, shape, "{at}: shape");
    let data = want["data"].as_array().expect("data");
    assert_eq!(got.data.len(), data.len(), "{at}: length");
    for (i, (g, w)) in got.data.iter().zip(data).enumerate() {
        let w = w.as_f64().expect("number");
        assert!(close(*g, w), "{at}[{i}]: {g} != {w}");
    }
}

/// Compare a value with its tagged JSON form (`{"dict": [[k, v], ...]}`, `{"int": 3}`, ...).
fn check(got: &PyValue, want: &Json, at: &str) {
    let (tag, w) = want
        .as_object()
        .and_then(|o| o.iter().next())
        .unwrap_or_else(|| panic!("{at}: bad expectation {want}"));
    match (tag.as_str(), got) {
        ("none", PyValue::None) => {}
        ("bool", PyValue::Bool(b)) => assert_eq!(Some(*b), w.as_bool(), "{at}"),
        ("int", PyValue::Int(i)) => assert_eq!(Some(*i), w.as_i64(), "{at}"),
        ("float", PyValue::Float(f)) => assert!(close(*f, w.as_f64().expect("f")), "{at}: {f} {w}"),
        ("str", PyValue::Str(s)) => assert_eq!(Some(s.as_str()), w.as_str(), "{at}"),
        ("bytes", PyValue::Bytes(b)) => {
            let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
            assert_eq!(Some(hex.as_str()), w.as_str(), "{at}");
        }
        ("array", PyValue::Array(a)) => check_array(a, w, at),
        ("list", PyValue::List(items)) | ("tuple", PyValue::Tuple(items)) => {
            let ws = w.as_array().expect("items");
            assert_eq!(items.len(), ws.len(), "{at}: length");
            for (i, (g, w)) in items.iter().zip(ws).enumerate() {
                check(g, w, &format!("{at}[{i}]"));
            }
        }
        ("dict", PyValue::Dict(items)) => {
            let ws = w.as_array().expect("items");
            assert_eq!(items.len(), ws.len(), "{at}: length");
            for (i, ((k, v), w)) in items.iter().zip(ws).enumerate() {
                check(k, &w[0], &format!("{at} key {i}"));
                check(v, &w[1], &format!("{at}[{k:?}]"));
            }
        }
        _ => panic!("{at}: got {got:?}, wanted {want}"),
    }
}

fn check_entry(got: &NpzEntry, want: &Json, at: &str) {
    match got {
        NpzEntry::Array(a) => check(&PyValue::Array(a.clone()), want, at),
        NpzEntry::Object(v) => check(v, want, at),
    }
}

fn err_npz(name: &str) -> String {
    match read_npz(&bytes(name)) {
        Ok(v) => panic!("{name}: accepted {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn err_npy(name: &str) -> String {
    match read_npy_entry(&bytes(name)) {
        Ok(v) => panic!("{name}: accepted {v:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_fixture_matches_numpy() {
    let mut seen = 0;
    for (name, want) in expected() {
        if name.starts_with("hostile_") {
            continue;
        }
        let b = bytes(&name);
        if name.ends_with(".npy") {
            check_array(&read_npy(&b).expect(&name), &want["array"], &name);
            check_entry(&read_npy_entry(&b).expect(&name), &want, &name);
        } else {
            let members = read_npz(&b).unwrap_or_else(|e| panic!("{name}: {e}"));
            let wants = want["members"].as_array().expect("members");
            let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
            let want_names: Vec<&str> =
                wants.iter().map(|w| w[0].as_str().expect("name")).collect();
            assert_eq!(names, want_names, "{name}: members in archive order");
            for ((member, entry), w) in members.iter().zip(wants) {
                check_entry(entry, &w[1], &format!("{name}:{member}"));
            }
        }
        seen += 1;
    }
    assert_eq!(seen, 22, "fixtures compared");
    // Every file beside them is compared here or refused in `hostile_files_are_refused`.
    let want = expected();
    for f in std::fs::read_dir(dir()).expect("fixture dir") {
        let name = f.expect("entry").file_name().to_string_lossy().into_owned();
        if name.ends_with(".npy") || name.ends_with(".npz") {
            assert!(
                want.contains_key(&name) || name.starts_with("hostile_"),
                "{name} untested"
            );
        }
    }
}

#[test]
fn contact_graspnet_keys_keep_their_types() {
    let members = read_npz(&bytes("cgn_float_keys.npz")).expect("cgn");
    let (name, NpzEntry::Object(scores)) = &members[1] else {
        panic!("scores is an object member")
    };
    assert_eq!(name, "scores");
    let keys: Vec<&PyValue> = scores
        .as_dict()
        .expect("dict")
        .iter()
        .map(|(k, _)| k)
        .collect();
    assert_eq!(
        keys,
        [
            &PyValue::Float(1.0),
            &PyValue::Float(3.0),
            &PyValue::Int(-1)
        ]
    );
    let s3 = scores
        .get(&PyValue::Int(3))
        .and_then(PyValue::as_array)
        .expect("key 3.0 as 3");
    assert_eq!(s3.shape, [2]);
    let members = read_npz(&bytes("cgn_int_keys.npz")).expect("cgn ints");
    let NpzEntry::Object(poses) = &members[0].1 else {
        panic!("object member")
    };
    let keys: Vec<&PyValue> = poses
        .as_dict()
        .expect("dict")
        .iter()
        .map(|(k, _)| k)
        .collect();
    assert_eq!(
        keys,
        [&PyValue::Int(4), &PyValue::Int(2), &PyValue::Int(-3)]
    );
    let p = poses
        .get(&PyValue::Int(4))
        .and_then(PyValue::as_array)
        .expect("poses");
    assert_eq!(p.shape, [3, 4, 4]);
    assert_eq!(p.data[15], 1.0);
    let g = read_npy(&bytes("grasps_f32.npy")).expect("grasps");
    assert_eq!(
        (g.ndim(), g.row(7).map(<[f64]>::len), g.row(8)),
        (2, Some(17), None)
    );
}

#[test]
fn hostile_files_are_refused() {
    assert_eq!(
        err_npz("hostile_os_system.npz"),
        "member 'scores': pickle global 'os.system' is not allowed \
         (only numpy array and scalar reconstruction is)"
    );
    assert_eq!(
        err_npy("hostile_truncated.npy"),
        "truncated: header says 64×17 float32 = 4352 bytes, 4000 present"
    );
    assert_eq!(
        err_npy("hostile_huge_shape.npy"),
        "shape 1099511627776×1099511627776×17 float32 overflows a 64-bit byte count"
    );
    assert_eq!(
        err_npy("hostile_big_shape.npy"),
        "truncated: header says 1000000000000×17 float32 = 68000000000000 bytes, 8 present"
    );
    assert_eq!(
        err_npy("hostile_deep_nesting.npy"),
        "pickle exceeds a limit: containers nested deeper than 100 levels"
    );
    assert_eq!(
        read_npy(&bytes("hostile_deep_nesting.npy")),
        Err(NpyError::ObjectArray)
    );
    let e = read_npy(&bytes("hostile_deep_nesting.npy")).expect_err("object");
    assert!(
        e.to_string().starts_with("object array (dtype '|O')"),
        "{e}"
    );
}

#[test]
fn damaged_archives_name_the_member() {
    let good = bytes("cgn_protocol2.npz");
    // Flip a byte inside the first member's pickle (stored, so its CRC catches it).
    let mut bad = good.clone();
    let at = 30 + "pred_grasps_cam.npy".len() + 200;
    bad[at] ^= 0x55;
    let e = read_npz(&bad).expect_err("crc").to_string();
    assert!(
        e.starts_with("member 'pred_grasps_cam': not a valid npz archive:"),
        "{e}"
    );
    assert!(read_npz(&good[..good.len() / 2])
        .expect_err("cut")
        .to_string()
        .starts_with("not a valid npz archive"));
    assert!(read_npz(b"not a zip").is_err());
    // A member that is not an npy file.
    let e = err_member_of(b"hello");
    assert!(e.starts_with("member 'x': not an npy file"), "{e}");
}

/// A one-member stored zip named `x.npy` holding `data` (CRC-32 computed here).
fn err_member_of(data: &[u8]) -> String {
    let crc = {
        let mut c = !0u32;
        for &b in data {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    (c >> 1) ^ 0xedb8_8320
                } else {
                    c >> 1
                };
            }
        }
        !c
    };
    let name = b"x.npy";
    let n = data.len() as u32;
    let mut z = Vec::new();
    let local = [
        &b"PK\x03\x04\x14\x00\x00\x00\x00\x00\x00\x00\x00\x00"[..],
        &crc.to_le_bytes(),
        &n.to_le_bytes(),
        &n.to_le_bytes(),
        &(name.len() as u16).to_le_bytes(),
        &[0, 0],
    ]
    .concat();
    z.extend_from_slice(&local);
    z.extend_from_slice(name);
    z.extend_from_slice(data);
    let cd_start = z.len() as u32;
    let central = [
        &b"PK\x01\x02\x14\x00\x14\x00\x00\x00\x00\x00\x00\x00\x00\x00"[..],
        &crc.to_le_bytes(),
        &n.to_le_bytes(),
        &n.to_le_bytes(),
        &(name.len() as u16).to_le_bytes(),
        &[0; 12],
        &0u32.to_le_bytes(),
    ]
    .concat();
    z.extend_from_slice(&central);
    z.extend_from_slice(name);
    let cd_len = z.len() as u32 - cd_start;
    let end = [
        &b"PK\x05\x06\x00\x00\x00\x00\x01\x00\x01\x00"[..],
        &cd_len.to_le_bytes(),
        &cd_start.to_le_bytes(),
        &[0, 0],
    ]
    .concat();
    z.extend_from_slice(&end);
    match read_npz(&z) {
        Ok(v) => panic!("accepted {v:?}"),
        Err(e) => e.to_string(),
    }
}

/// The object members' pickles, to mutate.
fn pickles() -> &'static [Vec<u8>] {
    static PICKLES: std::sync::OnceLock<Vec<Vec<u8>>> = std::sync::OnceLock::new();
    PICKLES.get_or_init(|| {
        [
            "cgn_float_keys.npz",
            "cgn_protocol0.npz",
            "cgn_protocol2.npz",
            "cgn_protocol5.npz",
            "object_2d.npz",
        ]
        .iter()
        .flat_map(|name| raw_members(&bytes(name)))
        .collect()
    })
}

/// The stored members' bytes after their npy header (the fixtures' pickles), found by
/// the local file headers of a stored archive.
fn raw_members(zip: &[u8]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(p) = zip[i..].windows(6).position(|w| w == b"\x93NUMPY") {
        let start = i + p;
        let hlen = u16::from_le_bytes([zip[start + 8], zip[start + 9]]) as usize;
        let data = start + 10 + hlen;
        let end = zip[data..]
            .windows(4)
            .position(|w| w == b"PK\x03\x04" || w == b"PK\x01\x02")
            .map_or(zip.len(), |e| data + e);
        out.push(zip[data..end].to_vec());
        i = end;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(b in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = unpickle(&b);
        let _ = read_npy(&b);
        let _ = read_npz(&b);
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        npy.extend_from_slice(&b);
        let _ = read_npy_entry(&npy);
    }

    #[test]
    fn mutated_pickles_never_panic(
        which in 0usize..1000,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<prop::sample::Index>(),
    ) {
        let all = pickles();
        let mut p = all[which % all.len()].clone();
        for (at, byte) in edits {
            let i = at.index(p.len());
            p[i] = byte;
        }
        let _ = unpickle(&p);
        let _ = unpickle(&p[..cut.index(p.len() + 1)]);
    }

    #[test]
    fn mutated_files_never_panic(
        which in 0usize..4,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4),
    ) {
        let name = ["numeric_compressed.npz", "cgn_int_key.npz", "fortran_i4_3d.npy", "version3_u2.npy"][which];
        let mut b = bytes(name);
        for (at, byte) in edits {
            let i = at.index(b.len());
            b[i] = byte;
        }
        let _ = read_npz(&b);
        let _ = read_npy_entry(&b);
    }
}
