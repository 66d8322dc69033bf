use estimation::search::SearchConfig;
use estimation::sweep::{self, Grid, Shard, SweepConfig};
fn main() {
    let mut grid = Grid::paper();
    if std::env::args().nth(2).as_deref() != Some("full") {
        grid.tau1 = vec![100.0];
        grid.tau2 = vec![6800.0];
    }
    let threads: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1);
    let cfg = SweepConfig { grid, k: 47979.257, search: SearchConfig::default(), shard: Shard::ALL, threads: Some(threads), progress: false };
    let t = std::time::Instant::now();
    let out = sweep::run(&cfg).unwrap();
    eprintln!("{} points in {:.2} s, {:.1} evals/pt", out.rows.len(), t.elapsed().as_secs_f64(), out.evaluations as f64 / out.rows.len() as f64);
    print!("{}", sweep::to_csv(&out.rows));
}
