//! Which chunks a process runs: shard K of N (1-based) takes the chunks c
//! with c mod N = K − 1, from `--shard K/N` or Slurm's job-array variables.

use super::StoreError;

fn bad(text: &str, message: &str) -> StoreError {
    StoreError::Shard { text: text.into(), message: message.into() }
}

fn parse(s: &str) -> Result<(usize, usize), StoreError> {
    let text = format!("--shard {s}");
    let (k, n) = s.split_once('/').ok_or_else(|| bad(&text, "expected K/N, e.g. 2/8"))?;
    let k: usize = k.trim().parse().map_err(|_| bad(&text, "K is not a number"))?;
    let n: usize = n.trim().parse().map_err(|_| bad(&text, "N is not a number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(bad(&text, "need 1 ≤ K ≤ N"));
    }
    Ok((k, n))
}

/// Shard (K, N) from `--shard K/N`, else Slurm's job-array variables, else 1/1.
pub fn shard_from(arg: Option<&str>) -> Result<(usize, usize), StoreError> {
    if let Some(s) = arg {
        return parse(s);
    }
    if let (Ok(id), Ok(count)) = (std::env::var("SLURM_ARRAY_TASK_ID"), std::env::var("SLURM_ARRAY_TASK_COUNT")) {
        let number = |var: &str, v: &str| v.parse::<usize>().map_err(|_| bad(&format!("{var} = {v}"), "not a number"));
        let min = std::env::var("SLURM_ARRAY_TASK_MIN").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
        let id = number("SLURM_ARRAY_TASK_ID", &id)?;
        let n = number("SLURM_ARRAY_TASK_COUNT", &count)?;
        // An id below the array's minimum would wrap around.
        let k = id.checked_sub(min).ok_or_else(|| bad(&format!("SLURM_ARRAY_TASK_ID = {id}"), &format!("below SLURM_ARRAY_TASK_MIN = {min}")))?;
        return parse(&format!("{}/{n}", k + 1));
    }
    Ok((1, 1))
}

/// The chunks of `chunks` that shard `(k, n)` runs.
pub fn shard_chunks(chunks: usize, (k, n): (usize, usize)) -> Vec<usize> {
    (0..chunks).filter(|c| c % n == k - 1).collect()
}
