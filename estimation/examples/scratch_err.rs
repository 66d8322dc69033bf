use fopid::reference::FixedTalbot;
use fopid::tuning::{tune_fopid, Spec};
use fopid::Plant;
use estimation::response::itae_of;

fn main() {
    let text = std::fs::read_to_string("data/sweep_paper.csv").unwrap();
    let rows: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    let mut seed = 12345u64;
    let mut pick = Vec::new();
    for _ in 0..40 { seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); pick.push((seed >> 33) as usize % rows.len()); }
    // hard corner
    pick.push(rows.iter().position(|r| r[0]==90.0 && r[1]==11000.0 && r[2]==70.0 && r[3]==30.0).unwrap());
    pick.push(rows.iter().position(|r| r[0]==90.0 && r[1]==11000.0 && r[2]==70.0 && r[3]==60.0).unwrap());
    pick.push(rows.iter().position(|r| r[0]==180.0 && r[1]==6000.0 && r[2]==70.0 && r[3]==30.0).unwrap());
    let ms = [16usize, 20, 24, 28, 32, 40, 48, 64];
    let ns = [100usize, 150, 200, 250, 300, 400];
    let blocks = [0.0, 0.125, 0.25, 0.5, 1.0, 2.0];
    let mut worst = vec![vec![0.0f64; blocks.len() - 1]; ms.len()];
    let mut worst_itae = vec![vec![0.0f64; ns.len()]; ms.len()];
    for &i in &pick {
        let r = &rows[i];
        let plant = Plant { k: 47979.257, tau1: r[0], tau2: r[1] };
        for a in [r[4], r[10]] {
            if !a.is_finite() { continue; }
            let p = tune_fopid(&plant, Spec { wc: r[2], pm_deg: r[3] }, a).unwrap().params;
            let fine: Vec<f64> = (1..=4000).map(|j| j as f64 * 0.0005).collect();
            let y = fopid::reference::step_response(&p, &plant, &fine).unwrap();
            let ef: Vec<f64> = y.iter().map(|v| 1.0 - v).collect();
            let itae_ref = itae_of(&fine, &ef);
            let y2 = fopid::reference::step_response_with(&p, &plant, &fine, fopid::reference::Method::DeHoog{terms: 80}).unwrap();
            let dh = y.iter().zip(&y2).map(|(a,b)| (a-b).abs()).fold(0.0, f64::max);
            let c48 = FixedTalbot::new(48, &fine).unwrap();
            let mut e48 = vec![0.0; fine.len()];
            c48.step_error(&p, &plant, &mut e48);
            let w48 = e48.iter().zip(&ef).map(|(a,b)| (a-b).abs()).fold(0.0, f64::max);
            let ts: Vec<f64> = (1..=400).map(|j| fine[j * 10 - 1]).collect();
            let es: Vec<f64> = (1..=400).map(|j| e48[j * 10 - 1]).collect();
            let rel = (itae_of(&ts, &es) - itae_ref).abs() / itae_ref;
            println!("{:?} a={a:.4} lam={:.4} dh40v80={dh:.1e} talbot48={w48:.1e} itae_rel={rel:.1e} e(2)={:.1e} itae={itae_ref:.3e}", &r[..4], p.lambda, ef[3999]);
            for (mi, &m) in ms.iter().enumerate() {
                let c = FixedTalbot::new(m, &fine).unwrap();
                let mut e = vec![0.0; fine.len()];
                c.step_error(&p, &plant, &mut e);
                for b in 0..blocks.len() - 1 {
                    for (j, t) in fine.iter().enumerate() {
                        if *t > blocks[b] && *t <= blocks[b + 1] {
                            worst[mi][b] = worst[mi][b].max((e[j] - ef[j]).abs());
                        }
                    }
                }
                for (ni, &n) in ns.iter().enumerate() {
                    let step = 4000 / n;
                    if 4000 % n != 0 { continue; }
                    let ts: Vec<f64> = (1..=n).map(|j| fine[j * step - 1]).collect();
                    let es: Vec<f64> = (1..=n).map(|j| e[j * step - 1]).collect();
                    let rel = (itae_of(&ts, &es) - itae_ref).abs() / itae_ref;
                    worst_itae[mi][ni] = worst_itae[mi][ni].max(rel);
                }
            }
        }
    }
    println!("max |e - e_ref| per block {:?}", blocks);
    for (mi, m) in ms.iter().enumerate() { println!("M={m:3} {:?}", worst[mi].iter().map(|v| format!("{v:.1e}")).collect::<Vec<_>>()); }
    println!("worst ITAE rel err, N = {:?}", ns);
    for (mi, m) in ms.iter().enumerate() { println!("M={m:3} {:?}", worst_itae[mi].iter().map(|v| format!("{v:.1e}")).collect::<Vec<_>>()); }
}
