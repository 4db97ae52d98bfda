use alsm_sim::protocol::*;
use alsm::{ClSetting, LrSetting};
fn main() {
    let t = std::time::Instant::now();
    for s in Setting::ALL {
        let r = run(&RunSpec::paper(s, LrSetting::R6, ClSetting::L6, 0, 1), &mut NoObserver).unwrap();
        println!("{:?} {:.2} half {:.2} early {:?} learn {} test {} pos {} neg {} allneg {} peak {} const {} wo {:.3} [{:.3},{:.3}] rates {:.1} {:.1} lr {} cl {}", s, r.success, r.success_at_half, r.early_fraction, r.learn_reaches, r.test_reaches, r.pos_known, r.neg_known, r.all_neg, r.peak_charge, r.constant_answer, r.wo_mean, r.wo_min, r.wo_max, r.rate_rest_hz, r.rate_reach_hz, r.final_lr, r.final_cl);
    }
    println!("{:?}", t.elapsed());
}
