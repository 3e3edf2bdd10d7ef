//! N environments stepped in parallel, with the "next step" autoreset of Gymnasium ≥ 1.0:
//! the step after an episode ended resets that environment (ignoring its action) and reports
//! the first observation of the new episode with reward 0 and both flags false.

use super::config::Overrides;
use super::env::{TaskEnv, WallContactTask, check_action};
use crate::error::Result;
use rayon::prelude::*;
use std::sync::Arc;

/// A batch of environments of one task, each with its own random stream.
#[derive(Clone, Debug)]
pub struct TaskBatch {
    envs: Vec<TaskEnv>,
    ended: Vec<bool>,
}

/// The output arrays of one batch step, one row per environment.
pub struct BatchOutput<'a> {
    /// Observations, `n × observation_dim`, row-major.
    pub observations: &'a mut [f64],
    /// Rewards.
    pub rewards: &'a mut [f64],
    /// Terminated flags.
    pub terminated: &'a mut [bool],
    /// Truncated flags.
    pub truncated: &'a mut [bool],
}

impl TaskBatch {
    /// `n ≥ 1` environments of `task`; environment i draws from stream `seed + i`.
    pub fn new(task: Arc<WallContactTask>, n: usize, seed: u64) -> Result<Self> {
        if n == 0 {
            return Err(crate::error::Error::input("num_envs", "must be at least 1"));
        }
        let envs = (0..n)
            .map(|i| TaskEnv::new(task.clone(), seed.wrapping_add(i as u64)))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            envs,
            ended: vec![false; n],
        })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: a batch has at least one environment.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[TaskEnv] {
        &self.envs
    }

    /// Resets every environment (with `seed`, environment i restarts stream `seed + i`) and
    /// writes the observations.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        overrides: &Overrides,
        observations: &mut [f64],
    ) -> Result<()> {
        let no = observations.len() / self.envs.len();
        for (i, (env, obs)) in self
            .envs
            .iter_mut()
            .zip(observations.chunks_mut(no))
            .enumerate()
        {
            env.reset(seed.map(|s| s.wrapping_add(i as u64)), overrides)?;
            env.observe(obs);
        }
        self.ended.fill(false);
        Ok(())
    }

    /// Steps every environment by its row of `actions` (`n × action_dim`), in parallel,
    /// writing into `out`; environments whose episode ended at the previous step are reset
    /// instead.
    pub fn step(&mut self, actions: &[f64], out: BatchOutput) -> Result<()> {
        let n = self.envs.len();
        let na = actions.len() / n;
        let no = out.observations.len() / n;
        for a in actions.chunks(na) {
            check_action(a, self.envs[0].task().action_dim())?;
        }
        self.envs
            .par_iter_mut()
            .zip(self.ended.par_iter_mut())
            .zip(actions.par_chunks(na))
            .zip(out.observations.par_chunks_mut(no))
            .zip(out.rewards.par_iter_mut())
            .zip(out.terminated.par_iter_mut())
            .zip(out.truncated.par_iter_mut())
            .with_min_len(8)
            .try_for_each(|((((((env, ended), a), obs), r), term), trunc)| {
                if *ended {
                    env.reset(None, &Overrides::default())?;
                    (*r, *term, *trunc, *ended) = (0.0, false, false, false);
                } else {
                    let s = env.step(a)?;
                    (*r, *term, *trunc) = (s.reward, s.terminated, s.truncated);
                    *ended = s.terminated || s.truncated;
                }
                env.observe(obs);
                Ok(())
            })
    }
}
