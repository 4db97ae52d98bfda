//! Pinned C-ABI results: the statistics, prediction and outputs of a seeded run through the
//! C ABI, in both arithmetics, as the code computed them before the C ABI moved into this
//! crate (commit ecfd6ab); the fixed-point run pinned again, on purpose, when its step moved
//! to 32-bit products (`alsm::q`), and when its quadratic moved to 16-bit precision (since
//! then one of its automatic rewards is of another kind than the f32 run's, and it ends
//! predicting another object: one chaotic run, not a measure of agreement, which the
//! arm-world comparison `alsm-sim fixed` gives). The core's own pins (checksums and saved
//! blobs) are in the root's tests/pinned.rs.
#![cfg(not(miri))] // thousands of steps of a 150-neuron network

use alsm::Config;
use alsm_ffi::*;

/// Through the C ABI: the statistics (the fixed-point ones converted to float) and the
/// prediction after a seeded run, in both arithmetics.
#[test]
fn c_abi_statistics_are_pinned() {
    let mut got = Vec::new();
    for arithmetic in [ALSM_ARITHMETIC_F32, ALSM_ARITHMETIC_FIXED] {
        let mut state = Box::new(alsm_t::zeroed());
        let net: *mut alsm_t = &mut *state;
        // SAFETY: `net` points to the live boxed state, which only these calls use; every
        // other pointer to a local of the size passed.
        let (st, object, ambiguity, out) = unsafe {
            let mut c = alsm_config_t::from(&Config::default());
            (c.n_objects, c.arithmetic, c.lr_setting, c.cl_setting) = (3, arithmetic, 3, 4);
            c.tf = 2_500;
            assert_eq!(alsm_init(net, &c), ALSM_OK);
            for k in 0..2_000u32 {
                let target = (k / 250 % 3) as i32;
                if k % 250 == 0 {
                    assert_eq!(alsm_set_target(net, target), ALSM_OK);
                }
                let sto: [f32; 3] =
                    core::array::from_fn(|i| if i as i32 == target { 260.0 } else { -40.0 });
                assert_eq!(alsm_step(net, sto.as_ptr(), 3), ALSM_OK);
                if k % 250 == 249 && k < 1_500 {
                    assert_eq!(alsm_reward(net, ALSM_REWARD_AUTO, target), ALSM_OK);
                }
            }
            let mut st = alsm_stats_t::default();
            assert_eq!(alsm_stats(net, &mut st), ALSM_OK);
            let (mut object, mut ambiguity) = (0, 0.0f32);
            assert_eq!(alsm_predict(net, &mut object, &mut ambiguity), ALSM_OK);
            let mut out = [0.0f32; 3];
            assert_eq!(alsm_outputs(net, out.as_mut_ptr(), 3), ALSM_OK);
            (st, object, ambiguity, out)
        };
        got.push((
            st.steps,
            st.spikes,
            st.learning_step,
            [
                st.rewards_pos_known,
                st.rewards_neg_known,
                st.rewards_all_neg,
            ],
            [
                st.peak_charge,
                st.leak,
                st.learning_rate,
                st.omega_in,
                st.omega_out,
                ambiguity,
            ]
            .map(f32::to_bits),
            object,
            out.map(f32::to_bits),
        ));
    }
    let f32_run = (
        2000,
        1545,
        2000,
        [1, 4, 1],
        [1159052283, 1028113312, 1064534982, 0, 0, 0],
        1,
        [3287501940, 1111782482, 3258706297],
    );
    let fixed_run = (
        2000,
        1548,
        2000,
        [0, 5, 1],
        [
            1159664864, 1027604480, 1064534982, 0, 1120403456, 1120403456,
        ],
        2,
        [3287475133, 3263268897, 3258985274],
    );
    assert_eq!(got, [f32_run, fixed_run]);
}
