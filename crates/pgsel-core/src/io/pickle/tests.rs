//! Hand-built and CPython-made pickles: every opcode family, every refusal.
use super::*;
use crate::io::npy::array::NdArray;

/// `pickle.dumps(V, protocol=P)` for P = 0..=5 (CPython 3.11), V as in `expected_v`.
const STREAMS: [&[u8]; 6] = [
    b"(dp0\x0aVs\x0ap1\x0aV\xe9\\U0001f600\\u000a\x0ap2\x0asVi\x0ap3\x0a(lp4\x0aI0\x0aaI-1\x0aaI255\x0aaI65535\x0aaI-2147483648\x0aaL1099511627776L\x0aaL-9223372036854775808L\x0aaL9223372036854775807L\x0aasVf\x0ap5\x0a(lp6\x0aF2.5\x0aaF-1e+300\x0aasVn\x0ap7\x0aNsVb\x0ap8\x0a(lp9\x0aI01\x0aaI00\x0aasVy\x0ap10\x0ac_codecs\x0aencode\x0ap11\x0a(V\\u0000\xffab\x0ap12\x0aVlatin1\x0ap13\x0atp14\x0aRp15\x0asVt\x0ap16\x0a(lp17\x0a(I1\x0atp18\x0aa(I1\x0aI2\x0atp19\x0aa(I1\x0aI2\x0aI3\x0atp20\x0aa(I1\x0aI2\x0aI3\x0aI4\x0atp21\x0aa(tasVl\x0ap22\x0a(lp23\x0a(lp24\x0aa(dp25\x0aas.",
    b"}q\x00(X\x01\x00\x00\x00sq\x01X\x07\x00\x00\x00\xc3\xa9\xf0\x9f\x98\x80\x0aq\x02X\x01\x00\x00\x00iq\x03]q\x04(K\x00J\xff\xff\xff\xffK\xffM\xff\xffJ\x00\x00\x00\x80L1099511627776L\x0aL-9223372036854775808L\x0aL9223372036854775807L\x0aeX\x01\x00\x00\x00fq\x05]q\x06(G@\x04\x00\x00\x00\x00\x00\x00G\xfe7\xe4<\x88\x00u\x9ceX\x01\x00\x00\x00nq\x07NX\x01\x00\x00\x00bq\x08]q\x09(I01\x0aI00\x0aeX\x01\x00\x00\x00yq\x0ac_codecs\x0aencode\x0aq\x0b(X\x05\x00\x00\x00\x00\xc3\xbfabq\x0cX\x06\x00\x00\x00latin1q\x0dtq\x0eRq\x0fX\x01\x00\x00\x00tq\x10]q\x11((K\x01tq\x12(K\x01K\x02tq\x13(K\x01K\x02K\x03tq\x14(K\x01K\x02K\x03K\x04tq\x15)eX\x01\x00\x00\x00lq\x16]q\x17(]q\x18}q\x19eu.",
    b"\x80\x02}q\x00(X\x01\x00\x00\x00sq\x01X\x07\x00\x00\x00\xc3\xa9\xf0\x9f\x98\x80\x0aq\x02X\x01\x00\x00\x00iq\x03]q\x04(K\x00J\xff\xff\xff\xffK\xffM\xff\xffJ\x00\x00\x00\x80\x8a\x06\x00\x00\x00\x00\x00\x01\x8a\x08\x00\x00\x00\x00\x00\x00\x00\x80\x8a\x08\xff\xff\xff\xff\xff\xff\xff\x7feX\x01\x00\x00\x00fq\x05]q\x06(G@\x04\x00\x00\x00\x00\x00\x00G\xfe7\xe4<\x88\x00u\x9ceX\x01\x00\x00\x00nq\x07NX\x01\x00\x00\x00bq\x08]q\x09(\x88\x89eX\x01\x00\x00\x00yq\x0ac_codecs\x0aencode\x0aq\x0bX\x05\x00\x00\x00\x00\xc3\xbfabq\x0cX\x06\x00\x00\x00latin1q\x0d\x86q\x0eRq\x0fX\x01\x00\x00\x00tq\x10]q\x11(K\x01\x85q\x12K\x01K\x02\x86q\x13K\x01K\x02K\x03\x87q\x14(K\x01K\x02K\x03K\x04tq\x15)eX\x01\x00\x00\x00lq\x16]q\x17(]q\x18}q\x19eu.",
    b"\x80\x03}q\x00(X\x01\x00\x00\x00sq\x01X\x07\x00\x00\x00\xc3\xa9\xf0\x9f\x98\x80\x0aq\x02X\x01\x00\x00\x00iq\x03]q\x04(K\x00J\xff\xff\xff\xffK\xffM\xff\xffJ\x00\x00\x00\x80\x8a\x06\x00\x00\x00\x00\x00\x01\x8a\x08\x00\x00\x00\x00\x00\x00\x00\x80\x8a\x08\xff\xff\xff\xff\xff\xff\xff\x7feX\x01\x00\x00\x00fq\x05]q\x06(G@\x04\x00\x00\x00\x00\x00\x00G\xfe7\xe4<\x88\x00u\x9ceX\x01\x00\x00\x00nq\x07NX\x01\x00\x00\x00bq\x08]q\x09(\x88\x89eX\x01\x00\x00\x00yq\x0aC\x04\x00\xffabq\x0bX\x01\x00\x00\x00tq\x0c]q\x0d(K\x01\x85q\x0eK\x01K\x02\x86q\x0fK\x01K\x02K\x03\x87q\x10(K\x01K\x02K\x03K\x04tq\x11)eX\x01\x00\x00\x00lq\x12]q\x13(]q\x14}q\x15eu.",
    b"\x80\x04\x95\xae\x00\x00\x00\x00\x00\x00\x00}\x94(\x8c\x01s\x94\x8c\x07\xc3\xa9\xf0\x9f\x98\x80\x0a\x94\x8c\x01i\x94]\x94(K\x00J\xff\xff\xff\xffK\xffM\xff\xffJ\x00\x00\x00\x80\x8a\x06\x00\x00\x00\x00\x00\x01\x8a\x08\x00\x00\x00\x00\x00\x00\x00\x80\x8a\x08\xff\xff\xff\xff\xff\xff\xff\x7fe\x8c\x01f\x94]\x94(G@\x04\x00\x00\x00\x00\x00\x00G\xfe7\xe4<\x88\x00u\x9ce\x8c\x01n\x94N\x8c\x01b\x94]\x94(\x88\x89e\x8c\x01y\x94C\x04\x00\xffab\x94\x8c\x01t\x94]\x94(K\x01\x85\x94K\x01K\x02\x86\x94K\x01K\x02K\x03\x87\x94(K\x01K\x02K\x03K\x04t\x94)e\x8c\x01l\x94]\x94(]\x94}\x94eu.",
    b"\x80\x05\x95\xae\x00\x00\x00\x00\x00\x00\x00}\x94(\x8c\x01s\x94\x8c\x07\xc3\xa9\xf0\x9f\x98\x80\x0a\x94\x8c\x01i\x94]\x94(K\x00J\xff\xff\xff\xffK\xffM\xff\xffJ\x00\x00\x00\x80\x8a\x06\x00\x00\x00\x00\x00\x01\x8a\x08\x00\x00\x00\x00\x00\x00\x00\x80\x8a\x08\xff\xff\xff\xff\xff\xff\xff\x7fe\x8c\x01f\x94]\x94(G@\x04\x00\x00\x00\x00\x00\x00G\xfe7\xe4<\x88\x00u\x9ce\x8c\x01n\x94N\x8c\x01b\x94]\x94(\x88\x89e\x8c\x01y\x94C\x04\x00\xffab\x94\x8c\x01t\x94]\x94(K\x01\x85\x94K\x01K\x02\x86\x94K\x01K\x02K\x03\x87\x94(K\x01K\x02K\x03K\x04t\x94)e\x8c\x01l\x94]\x94(]\x94}\x94eu.",
];
/// `pickle.dumps([bytearray(b'\x01\x02'), 3], protocol=5)`.
const BYTEARRAY5: &[u8] = b"\x80\x05\x95\x13\x00\x00\x00\x00\x00\x00\x00]\x94(\x96\x02\x00\x00\x00\x00\x00\x00\x00\x01\x02\x94K\x03e.";
/// `pickle.dumps(numpy.float32(3.0), protocol=2)` (bytes via `_codecs.encode`).
const F32_SCALAR2: &[u8] = b"\x80\x02cnumpy._core.multiarray\x0ascalar\x0aq\x00cnumpy\x0adtype\x0aq\x01X\x02\x00\x00\x00f4q\x02\x89\x88\x87q\x03Rq\x04(K\x03X\x01\x00\x00\x00<q\x05NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tq\x06bc_codecs\x0aencode\x0aq\x07X\x04\x00\x00\x00\x00\x00@@q\x08X\x06\x00\x00\x00latin1q\x09\x86q\x0aRq\x0b\x86q\x0cRq\x0d.";
/// `pickle.dumps(numpy.uint64(2**64 - 1), protocol=4)`.
const U64_MAX4: &[u8] = b"\x80\x04\x95j\x00\x00\x00\x00\x00\x00\x00\x8c\x16numpy._core.multiarray\x94\x8c\x06scalar\x94\x93\x94\x8c\x05numpy\x94\x8c\x05dtype\x94\x93\x94\x8c\x02u8\x94\x89\x88\x87\x94R\x94(K\x03\x8c\x01<\x94NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00t\x94bC\x08\xff\xff\xff\xff\xff\xff\xff\xff\x94\x86\x94R\x94.";
/// `pickle.dumps(numpy.arange(6, dtype='>f4').reshape(2, 3).T, protocol=P)` for P = 3, 5 (Fortran order).
const FORTRAN3: &[u8] = b"\x80\x03cnumpy._core.multiarray\x0a_reconstruct\x0aq\x00cnumpy\x0andarray\x0aq\x01K\x00\x85q\x02C\x01bq\x03\x87q\x04Rq\x05(K\x01K\x03K\x02\x86q\x06cnumpy\x0adtype\x0aq\x07X\x02\x00\x00\x00f4q\x08\x89\x88\x87q\x09Rq\x0a(K\x03X\x01\x00\x00\x00>q\x0bNNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tq\x0cb\x88C\x18\x00\x00\x00\x00?\x80\x00\x00@\x00\x00\x00@@\x00\x00@\x80\x00\x00@\xa0\x00\x00q\x0dtq\x0eb.";
const FORTRAN5: &[u8] = b"\x80\x05\x95\x8e\x00\x00\x00\x00\x00\x00\x00\x8c\x13numpy._core.numeric\x94\x8c\x0b_frombuffer\x94\x93\x94(\x96\x18\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00?\x80\x00\x00@\x00\x00\x00@@\x00\x00@\x80\x00\x00@\xa0\x00\x00\x94\x8c\x05numpy\x94\x8c\x05dtype\x94\x93\x94\x8c\x02f4\x94\x89\x88\x87\x94R\x94(K\x03\x8c\x01>\x94NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00t\x94bK\x03K\x02\x86\x94\x8c\x01F\x94t\x94R\x94.";
/// `pickle.dumps(numpy.array(True), protocol=4)` (a 0-d bool array).
const BOOL0D: &[u8] = b"\x80\x04\x95\x87\x00\x00\x00\x00\x00\x00\x00\x8c\x16numpy._core.multiarray\x94\x8c\x0c_reconstruct\x94\x93\x94\x8c\x05numpy\x94\x8c\x07ndarray\x94\x93\x94K\x00\x85\x94C\x01b\x94\x87\x94R\x94(K\x01)h\x03\x8c\x05dtype\x94\x93\x94\x8c\x02b1\x94\x89\x88\x87\x94R\x94(K\x03\x8c\x01|\x94NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00t\x94b\x89C\x01\x01\x94t\x94b.";

fn err(b: &[u8]) -> String {
    match unpickle(b) {
        Ok(v) => panic!("accepted {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

fn s(x: &str) -> PyValue {
    PyValue::Str(x.to_string())
}

fn ints(v: &[i64]) -> PyValue {
    PyValue::Tuple(v.iter().map(|&i| PyValue::Int(i)).collect())
}

fn expected_v() -> PyValue {
    use PyValue::*;
    Dict(vec![
        (s("s"), s("é😀\n")),
        (
            s("i"),
            List(
                [0, -1, 255, 65535, -(1 << 31), 1 << 40, i64::MIN, i64::MAX]
                    .into_iter()
                    .map(Int)
                    .collect(),
            ),
        ),
        (s("f"), List(vec![Float(2.5), Float(-1e300)])),
        (s("n"), None),
        (s("b"), List(vec![Bool(true), Bool(false)])),
        (s("y"), Bytes(vec![0, 0xff, b'a', b'b'])),
        (
            s("t"),
            List(vec![
                ints(&[1]),
                ints(&[1, 2]),
                ints(&[1, 2, 3]),
                ints(&[1, 2, 3, 4]),
                ints(&[]),
            ]),
        ),
        (s("l"), List(vec![List(vec![]), Dict(vec![])])),
    ])
}

#[test]
fn cpython_streams_of_every_protocol() {
    for (p, stream) in STREAMS.iter().enumerate() {
        assert_eq!(
            unpickle(stream).expect("stream"),
            expected_v(),
            "protocol {p}"
        );
    }
    let v = unpickle(BYTEARRAY5).expect("bytearray");
    assert_eq!(
        v,
        PyValue::List(vec![PyValue::Bytes(vec![1, 2]), PyValue::Int(3)])
    );
}

#[test]
fn numpy_scalars_and_arrays() {
    assert_eq!(unpickle(F32_SCALAR2), Ok(PyValue::Float(3.0)));
    assert!(err(U64_MAX4)
        .contains("uint64 scalar 18446744073709552000 does not fit in a 64-bit signed integer"));
    let want = PyValue::Array(NdArray {
        shape: vec![3, 2],
        data: vec![0.0, 3.0, 1.0, 4.0, 2.0, 5.0],
    });
    assert_eq!(unpickle(FORTRAN3), Ok(want.clone()));
    assert_eq!(unpickle(FORTRAN5), Ok(want));
    let want = PyValue::Array(NdArray {
        shape: vec![],
        data: vec![1.0],
    });
    assert_eq!(unpickle(BOOL0D), Ok(want));
}

#[test]
fn text_opcodes_and_stack_ops() {
    // STRING, BINSTRING, SHORT_BINSTRING, DUP, POP, POP_MARK, PUT/GET text, LONG_BINPUT/GET,
    // BINBYTES8, BINUNICODE8, LONG4, READONLY_BUFFER, DICT, LIST, trailing bytes after STOP.
    let b = cat(&[
        b"(S'a\\'b\\x41'\nT\x02\x00\x00\x00cdU\x01e",
        b"I7\n2",   // DUP
        b"0",       // POP
        b"(K\x011", // MARK, POP_MARK
        b"p9\ng9\n",
        b"r\x05\x00\x00\x00j\x05\x00\x00\x00",
        b"\x8e\x01\x00\x00\x00\x00\x00\x00\x00z\x98",
        b"\x8d\x01\x00\x00\x00\x00\x00\x00\x00u",
        b"\x8b\x03\x00\x00\x00\x00\x80\x00", // LONG4 32768
        b"l(K\x01K\x02d",
        b"\x86.garbage",
    ]);
    use PyValue::*;
    let want = Tuple(vec![
        List(vec![
            s("a'bA"),
            s("cd"),
            s("e"),
            Int(7),
            Int(7),
            Int(7),
            Bytes(b"z".to_vec()),
            s("u"),
            Int(32768),
        ]),
        Dict(vec![(Int(1), Int(2))]),
    ]);
    assert_eq!(unpickle(&b), Ok(want));
    assert_eq!(
        unpickle(b"\x80\x05\x95\x03\x00\x00\x00\x00\x00\x00\x00K\x05."),
        Ok(Int(5))
    );
    assert_eq!(unpickle(b"F1e-3\n."), Ok(Float(1e-3)));
    assert_eq!(unpickle(b"\x8a\x01\xfe."), Ok(Int(-2)));
    assert_eq!(
        unpickle(b"]K\x01\x8c\x01x\x94s."),
        Err(PickleError::Malformed {
            opcode: "SETITEM",
            at: 7,
            message: "setting items of a list, not a dict".into(),
        })
    );
}

#[test]
fn forbidden_globals_are_named() {
    let want =
        "pickle global 'os.system' is not allowed (only numpy array and scalar reconstruction is)";
    assert_eq!(err(b"\x80\x02cos\nsystem\nX\x02\x00\x00\x00ls\x85R."), want);
    assert_eq!(
        err(b"\x80\x04\x8c\x08builtins\x8c\x04eval\x93."),
        "pickle global 'builtins.eval' is not allowed (only numpy array and scalar reconstruction is)"
    );
    // Near misses of the allow-list.
    for (m, n) in [
        ("numpy.core.multiarray", "_reconstructx"),
        ("numpy", "load"),
        ("numpy.lib.npyio", "load"),
        ("numpy._core.multiarray", "frombuffer"),
        ("numpy.core.numeric", "_reconstruct"),
        ("_codecs", "decode"),
        ("numpyx.core.multiarray", "scalar"),
        ("numpy.ma.core", "_mareconstruct"),
    ] {
        let b = format!("c{m}\n{n}\n.");
        assert!(
            err(b.as_bytes()).contains(&format!("'{m}.{n}' is not allowed")),
            "{m}.{n}"
        );
    }
    // The name in the message is escaped and shortened.
    let long = format!("c{}\nx\x01\n.", "a".repeat(200));
    let e = err(long.as_bytes());
    assert!(e.contains("aaaa…") && !e.contains(&"a".repeat(100)), "{e}");
}

#[test]
fn forbidden_opcodes_are_named() {
    let cases: &[(&[u8], &str)] = &[
        (b"(ios\nsystem\n.", "pickle opcode INST at byte 1 is not allowed (it would instantiate 'os.system')"),
        (b"(cnumpy\nndarray\no.", "pickle opcode OBJ at byte 16 is not allowed (it would instantiate 'numpy.ndarray')"),
        (b"\x80\x02cnumpy\nndarray\n)\x81.", "pickle opcode NEWOBJ at byte 18 is not allowed (it would instantiate 'numpy.ndarray')"),
        (b"\x80\x04cnumpy\ndtype\n)}\x92.", "pickle opcode NEWOBJ_EX at byte 17 is not allowed (it would instantiate 'numpy.dtype')"),
        (b"K\x01)\x81.", "pickle opcode NEWOBJ at byte 3 is not allowed (it would instantiate a class)"),
        (b"Pfoo\n.", "pickle opcode PERSID at byte 0 is not allowed (persistent ids are resolved by the pickler's own code)"),
        (b"K\x01Q.", "pickle opcode BINPERSID at byte 2 is not allowed (persistent ids are resolved by the pickler's own code)"),
        (b"\x82\x01.", "pickle opcode EXT1 at byte 0 is not allowed (it would look a class up in the copyreg extension registry)"),
        (b"\x83\x01\x00.", "EXT2 at byte 0"),
        (b"\x84\x01\x00\x00\x00.", "EXT4 at byte 0"),
        (b"\x80\x05\x97.", "NEXT_BUFFER at byte 2 is not allowed (out-of-band buffers are not available)"),
    ];
    for (b, want) in cases {
        let got = err(b);
        assert!(got.contains(want), "{got}\n  wanted {want}");
    }
}

#[test]
fn malformed_streams() {
    let cases: &[(&[u8], &str)] = &[
        (
            b"",
            "pickle truncated at byte 0: the stream ends before its STOP opcode",
        ),
        (
            b"K\x01",
            "pickle truncated at byte 2: the stream ends before its STOP opcode",
        ),
        (
            b"X\x64\x00\x00\x00abc.",
            "pickle truncated at byte 5: BINUNICODE needs 100 bytes, 4 present",
        ),
        (
            b"\x8e\x00\x00\x00\x00\x00\x00\x00\x80.",
            "BINBYTES8 needs 9223372036854775808 bytes, 1 present",
        ),
        (
            b"\x95\xff\x00\x00\x00\x00\x00\x00\x00K\x01.",
            "FRAME of 255 bytes, 3 present",
        ),
        (b"\xff", "pickle byte 0: 0xff is not a pickle opcode"),
        (b"\x80\x06.", "pickle protocol 6 (0 to 5 are known)"),
        (b"R.", "pickle byte 0 (REDUCE): stack underflow"),
        (b"K\x01(a.", "APPEND): stack underflow"),
        (b"e.", "APPENDS): no MARK to pop to"),
        (b"h\x03.", "BINGET): memo key 3 was never stored"),
        (b"gx\n.", "'x' is not a memo key"),
        (b"Ix\n.", "pickle byte 0 (INT): 'x' is not an integer"),
        (b"L12x\n.", "(LONG): '12x' is not an integer"),
        (b"Fx\n.", "'x' is not a float"),
        (
            b"I99999999999999999999\n.",
            "integer 99999999999999999999 does not fit in 64 bits",
        ),
        (b"L-99999999999999999999L\n.", "does not fit in 64 bits"),
        (
            b"\x8a\x09\x00\x00\x00\x00\x00\x00\x00\x80\x00.",
            "integer of 9 bytes does not fit in 64 bits",
        ),
        (b"T\xff\xff\xff\xff.", "negative length -1"),
        (b"U\x01\xe9.", "Python 2 str is not ASCII"),
        (b"Sabc\n.", "STRING argument is not a quoted string"),
        (b"V\\u12\n.", "bad \\u escape"),
        (b"X\x01\x00\x00\x00\xff.", "string is not valid UTF-8"),
        (b"c\xff\nx\n.", "its text argument is not UTF-8"),
        (b"cos", "GLOBAL needs a line ending in a newline"),
        (b"\x8f.", "sets have no value form here"),
        (b"(K\x01d.", "an odd number of keys and values"),
        (b"}(K\x01u.", "an odd number of keys and values"),
        (
            b"K\x01K\x02\x93.",
            "STACK_GLOBAL): module and name must be str",
        ),
        (b"K\x01)R.", "calling a int is not allowed"),
        (
            b"c_codecs\nencode\nK\x01R.",
            "_codecs.encode called with a int, not a tuple",
        ),
        (
            b"c_codecs\nencode\nX\x01\x00\x00\x00aX\x05\x00\x00\x00utf-8\x86R.",
            "codec 'utf-8' (only 'latin1' is allowed)",
        ),
        (
            b"c_codecs\nencode\nX\x02\x00\x00\x00\xc4\x80X\x06\x00\x00\x00latin1\x86R.",
            "text is not latin-1",
        ),
        (
            b"c_codecs\nencode\nK\x01\x85R.",
            "takes 2 arguments here, not 1",
        ),
        (
            b"c_codecs\nencode\nK\x01K\x02\x86R.",
            "must get (str, 'latin1')",
        ),
        (
            b"cnumpy\nndarray\n)R.",
            "calling numpy.ndarray is not allowed",
        ),
        (
            b"cnumpy\ndtype\nX\x03\x00\x00\x00c16\x89\x88\x87R.",
            "pickled array: unsupported dtype 'c16'",
        ),
        (
            b"cnumpy\ndtype\nK\x01\x89\x88\x87R.",
            "numpy.dtype argument 1 must be a str, not int",
        ),
        (
            b"]K\x01b.",
            "BUILD on a list is not allowed (only numpy.dtype and numpy.ndarray states are)",
        ),
        (b"]K\x01\x85b.", "BUILD on a list is not allowed"),
        (
            b"cnumpy\ndtype\n.",
            "pickle result holds 'numpy.dtype', which has no value form",
        ),
        (b"\x80\x05K\x01\x98\x97.", "NEXT_BUFFER"),
        (b"\x98.", "READONLY_BUFFER): stack underflow"),
        (b"K\x01", "truncated"),
        (b"N", "truncated at byte 1"),
    ];
    for (b, want) in cases {
        let got = err(b);
        assert!(
            got.contains(want),
            "{:?}: {got}\n  wanted {want}",
            String::from_utf8_lossy(b)
        );
    }
}

const DTYPE_F4: &[u8] = b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x03X\x01\x00\x00\x00<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb";
const DTYPE_O8: &[u8] = b"cnumpy\ndtype\nX\x02\x00\x00\x00O8\x89\x88\x87R(K\x03X\x01\x00\x00\x00|NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK?tb";
const RECON: &[u8] = b"cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\nK\x00\x85C\x01b\x87R";
const SCALAR: &[u8] = b"cnumpy._core.multiarray\nscalar\n";
const FROMBUF: &[u8] = b"cnumpy._core.numeric\n_frombuffer\n";

#[test]
fn numpy_shapes_are_checked() {
    let ok = cat(&[
        RECON,
        b"(K\x01K\x02\x85",
        DTYPE_F4,
        b"\x89C\x08\x00\x00\x80?\x00\x00\x00@tb.",
    ]);
    assert_eq!(
        unpickle(&ok),
        Ok(PyValue::Array(NdArray {
            shape: vec![2],
            data: vec![1.0, 2.0]
        }))
    );
    let four = cat(&[
        RECON,
        b"(K\x02\x85",
        DTYPE_F4,
        b"K\x00C\x08\x00\x00\x80?\x00\x00\x00@tb.",
    ]);
    assert_eq!(
        unpickle(&four),
        Ok(PyValue::Array(NdArray {
            shape: vec![2],
            data: vec![1.0, 2.0]
        }))
    );
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (cat(&[RECON, b"(K\x01K\x03\x85", DTYPE_F4, b"\x89C\x08\x00\x00\x80?\x00\x00\x00@tb."]),
            "pickled array: truncated: pickle state says 3 float32 = 12 bytes, 8 present"),
        (cat(&[RECON, b"(K\x01J\xff\xff\xff\xff\x85", DTYPE_F4, b"\x89C\x00tb."]), "ndarray shape: dimension -1 is negative"),
        (cat(&[RECON, b"(K\x01)", DTYPE_F4, b"\x89]tb."]), "float32 ndarray data must be bytes, not list"),
        (cat(&[RECON, b"(K\x01)", DTYPE_O8, b"\x89C\x00tb."]), "object ndarray data must be a list, not bytes"),
        (cat(&[RECON, b"(K\x01K\x02\x85", DTYPE_O8, b"\x89](K\x01etb."]), "object ndarray of shape [2] needs 2 items, the state has 1"),
        (cat(&[RECON, b"(K\x02)", DTYPE_F4, b"\x89C\x04\x00\x00\x00\x00tb."]), "numpy.ndarray state must be (1, shape, dtype, is_fortran, data)"),
        (cat(&[RECON, b"(K\x01)K\x00\x89C\x04\x00\x00\x00\x00tb."]), "ndarray dtype must be a numpy.dtype, not int"),
        (cat(&[RECON, b"(K\x01)", DTYPE_F4, b"K\x05C\x04\x00\x00\x00\x00tb."]), "ndarray is_fortran must be a bool, not int"),
        (cat(&[RECON, b"K\x01b."]), "state of a numpy.ndarray without state must be a tuple, not int"),
        (cat(&[RECON, b"."]), "pickle result holds numpy.ndarray without state"),
        (b"cnumpy.core.multiarray\n_reconstruct\ncnumpy\ndtype\nK\x00\x85C\x01b\x87R.".to_vec(),
            "_reconstruct of 'numpy.dtype' (only numpy.ndarray is allowed)"),
        (b"cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\nK\x00C\x01b\x87R.".to_vec(), "argument 2 must be a shape tuple, not int"),
        (b"cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\nK\x00\x85K\x00\x87R.".to_vec(), "argument 3 must be a type code, not int"),
        (cat(&[SCALAR, DTYPE_F4, b"C\x02\x00\x00\x86R."]), "a float32 scalar needs 4 bytes, not 2"),
        (cat(&[SCALAR, DTYPE_O8, b"C\x08\x00\x00\x00\x00\x00\x00\x00\x00\x86R."]), "object scalars are not allowed"),
        (cat(&[SCALAR, b"K\x01C\x00\x86R."]), "argument 1 must be a numpy.dtype, not int"),
        (cat(&[SCALAR, DTYPE_F4, b"K\x00\x86R."]), "argument 2 must be bytes, not int"),
        (cat(&[FROMBUF, b"(C\x04\x00\x00\x80?", DTYPE_F4, b"K\x01\x85X\x01\x00\x00\x00AtR."]), "argument 4 must be 'C' or 'F', not str"),
        (cat(&[FROMBUF, b"(C\x04\x00\x00\x80?", DTYPE_F4, b"K\x02\x85X\x01\x00\x00\x00CtR."]), "truncated: pickle state says 2 float32 = 8 bytes, 4 present"),
        (cat(&[FROMBUF, b"(C\x04\x00\x00\x80?", DTYPE_F4, b"K\x01X\x01\x00\x00\x00CtR."]), "_frombuffer shape: must be a tuple, not int"),
        (cat(&[FROMBUF, b"(K\x00", DTYPE_F4, b"K\x01\x85X\x01\x00\x00\x00CtR."]), "argument 1 must be bytes, not int"),
        (cat(&[FROMBUF, b"(C\x00K\x00)X\x01\x00\x00\x00CtR."]), "argument 2 must be a numpy.dtype, not int"),
        (cat(&[FROMBUF, b"(C\x00", DTYPE_F4, b"(K\x01X\x00\x00\x00\x00tX\x01\x00\x00\x00CtR."]), "dimension must be an int, not str"),
        (cat(&[DTYPE_F4, b")b."]), "BUILD on a numpy.dtype is not allowed"),
        (b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x03X\x01\x00\x00\x00<N(X\x01\x00\x00\x00aK\x00tNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb.".to_vec(),
            "unsupported dtype '<f4 with subarray or fields (structured)'"),
        (b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x04X\x01\x00\x00\x00<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00}X\x01\x00\x00\x00aK\x01stb.".to_vec(),
            "unsupported dtype '<f4 with metadata'"),
        (b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x03X\x01\x00\x00\x00!NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb.".to_vec(),
            "unsupported dtype '!f4'"),
        (b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x03X\x02\x00\x00\x00<<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb.".to_vec(),
            "byte order must be one character"),
        (b"cnumpy\ndtype\nX\x02\x00\x00\x00f4\x89\x88\x87R(K\x02tb.".to_vec(), "numpy.dtype state must be (3 or 4"),
    ];
    for (b, want) in cases {
        let got = err(&b);
        assert!(got.contains(want), "{got}\n  wanted {want}");
    }
}

#[test]
fn object_arrays_and_memo_sharing() {
    // A 0-d object array holding a dict {-1: [x, x]} where x is one memoized list that is
    // appended to after it was memoized: both references see it whole.
    let b = cat(&[
        RECON,
        b"(K\x01)",
        DTYPE_O8,
        b"\x89](}J\xff\xff\xff\xff]q\x07h\x07\x86sh\x07K\x05a0etb.",
    ]);
    let x = PyValue::List(vec![PyValue::Int(5)]);
    let want = PyValue::Dict(vec![(PyValue::Int(-1), PyValue::Tuple(vec![x.clone(), x]))]);
    assert_eq!(unpickle(&b), Ok(want));
}

#[test]
fn limits_hold() {
    // Nesting deeper than MAX_DEPTH.
    let deep = cat(&[&[b']'; 150][..], &[b'a'; 149][..], b"."]);
    assert_eq!(
        err(&deep),
        format!("pickle exceeds a limit: containers nested deeper than {MAX_DEPTH} levels")
    );
    let shallow = cat(&[&[b']'; 50][..], &[b'a'; 49][..], b"."]);
    assert!(unpickle(&shallow).is_ok());
    // A list that contains itself.
    assert!(err(b"]q\x00h\x00a.").contains("nested deeper than"));
    // Doubling through the memo: 2^60 leaves from a few hundred bytes.
    let mut b = b"]q\x00".to_vec();
    for i in 0..60u8 {
        b.extend_from_slice(&[b'h', i, b'h', i, 0x86, b'q', i + 1]);
    }
    b.push(b'.');
    assert_eq!(
        err(&b),
        "pickle exceeds a limit: more objects and array elements than the input's size allows"
    );
    // Memo keys far apart allocate nothing.
    assert_eq!(
        unpickle(b"K\x01r\xff\xff\xff\xff0j\xff\xff\xff\xff."),
        Ok(PyValue::Int(1))
    );
}
