//! `alsm_load` on arbitrary bytes, into a fresh or an initialised state.
//!
//! Invariants: the return code is documented; on error the state's bytes are unchanged and
//! the Rust `verify` agrees; on success the network keeps its invariants while it steps, and
//! saving it again gives back exactly the bytes that were loaded.
//!
//! The first byte picks the mode: bit 0 set means "fix the CRC" (the harness rewrites the
//! CRC at the declared length, so the fuzzer gets past it to the configuration and value
//! checks); bit 1 set means load into an initialised state instead of a zeroed one.
#![no_main]

use alsm::ffi::*;
use alsm::flash::FlashNetwork;
use crc::{Crc, CRC_32_ISO_HDLC};
use libfuzzer_sys::fuzz_target;

const DOCUMENTED: [i32; 9] = [
    ALSM_OK,
    ALSM_ERR_NULL,
    ALSM_ERR_BUFFER_TOO_SMALL,
    ALSM_ERR_TRUNCATED,
    ALSM_ERR_BAD_MAGIC,
    ALSM_ERR_FORMAT_VERSION,
    ALSM_ERR_CRC,
    ALSM_ERR_INCOMPATIBLE,
    ALSM_ERR_CORRUPT,
];

fuzz_target!(|input: &[u8]| {
    let Some((&mode, rest)) = input.split_first() else {
        return;
    };
    let mut blob = rest.to_vec();
    if mode & 1 == 1 && blob.len() >= 12 {
        let declared = u32::from_le_bytes([blob[8], blob[9], blob[10], blob[11]]) as usize;
        if (16..=blob.len()).contains(&declared) {
            let crc = Crc::<u32>::new(&CRC_32_ISO_HDLC).checksum(&blob[..declared - 4]);
            blob[declared - 4..declared].copy_from_slice(&crc.to_le_bytes());
        }
    }
    let mut net = Box::new(alsm_t::zeroed());
    if mode & 2 == 2 {
        let mut c = alsm_config_t::from(&alsm::Config::default());
        c.n_objects = 3;
        assert_eq!(alsm_init(&mut *net, &c), ALSM_OK);
    }
    let before = *net.as_bytes();
    let code = alsm_load(&mut *net, blob.as_ptr(), blob.len());
    assert!(DOCUMENTED.contains(&code), "undocumented code {code}");
    let verified = FlashNetwork::verify(&blob);
    assert_eq!(
        code == ALSM_OK,
        verified.is_ok(),
        "load {code}, verify {verified:?}"
    );
    if code != ALSM_OK {
        assert!(*net.as_bytes() == before, "code {code} changed the state");
        return;
    }
    let n = net.network().map(|n| n.n_objects()).expect("loaded");
    net.network().unwrap().check_invariants().unwrap();
    // Saving again gives back the bytes that were loaded.
    let mut again = vec![0u8; ALSM_SAVE_MAX_SIZE];
    let mut written = 0;
    assert_eq!(
        alsm_save(&*net, again.as_mut_ptr(), again.len(), &mut written),
        ALSM_OK
    );
    assert_eq!(
        &again[..written],
        &blob[..written],
        "save after load differs"
    );
    // And the restored network steps and learns within its bounds.
    let sto = [400.0f32; 8];
    for k in 0..50 {
        assert_eq!(alsm_step(&mut *net, sto.as_ptr(), n), ALSM_OK);
        if k % 25 == 24 {
            assert_eq!(alsm_reward(&mut *net, ALSM_REWARD_AUTO, 0), ALSM_OK);
        }
    }
    net.network().unwrap().check_invariants().unwrap();
});
