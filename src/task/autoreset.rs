//! The autoreset wrapper and the batch: an environment whose ended episode restarts by
//! itself, in Gymnasium ≥ 1.0's "next step" or "same step" convention, and N of them stepped
//! in parallel.

use super::config::Overrides;
use super::env::{StepOutcome, TaskEnv, WallContactTask, check_action};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::sync::Arc;

/// When an ended episode restarts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AutoresetMode {
    /// The step after an episode ended resets the environment (ignoring its action) and
    /// reports the new episode's first observation with reward 0 and both flags false.
    #[default]
    NextStep,
    /// The step that ends an episode reports its reward and flags, the final observation
    /// separately, and the new episode's first observation as the observation.
    SameStep,
}

impl AutoresetMode {
    /// Parses `"next-step"` or `"same-step"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "next-step" => Ok(AutoresetMode::NextStep),
            "same-step" => Ok(AutoresetMode::SameStep),
            _ => Err(Error::input(
                "autoreset_mode",
                format!("must be \"next-step\" or \"same-step\" (got \"{s}\")"),
            )),
        }
    }

    /// The mode's name.
    pub fn name(self) -> &'static str {
        match self {
            AutoresetMode::NextStep => "next-step",
            AutoresetMode::SameStep => "same-step",
        }
    }
}

/// What one autoreset step reported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoresetStep {
    /// The reward (0 on a next-step reset).
    pub reward: f64,
    /// The episode terminated at this step.
    pub terminated: bool,
    /// The episode was truncated at this step.
    pub truncated: bool,
    /// The environment was reset at this step: in next-step mode instead of stepping, in
    /// same-step mode after the ending step (the final observation was written).
    pub reset: bool,
}

/// An environment that restarts its ended episodes by itself.
#[derive(Clone, Debug)]
pub struct AutoReset {
    env: TaskEnv,
    mode: AutoresetMode,
    ended: bool,
}

impl AutoReset {
    /// Wraps `env`.
    pub fn new(env: TaskEnv, mode: AutoresetMode) -> Self {
        Self {
            env,
            mode,
            ended: false,
        }
    }

    /// The environment.
    pub fn env(&self) -> &TaskEnv {
        &self.env
    }

    /// The autoreset mode.
    pub fn mode(&self) -> AutoresetMode {
        self.mode
    }

    /// Resets the environment by hand (with `seed`, its stream restarts) and writes the
    /// observation.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        overrides: &Overrides,
        obs: &mut [f64],
    ) -> Result<()> {
        self.env.reset(seed, overrides)?;
        self.env.observe(obs);
        self.ended = false;
        Ok(())
    }

    /// One step of `action`, writing the observation into `obs` and, in same-step mode when
    /// the episode ends, the final observation into `final_obs`.
    pub fn step(
        &mut self,
        action: &[f64],
        obs: &mut [f64],
        final_obs: &mut [f64],
    ) -> Result<AutoresetStep> {
        if self.ended {
            self.env.reset(None, &Overrides::default())?;
            self.env.observe(obs);
            self.ended = false;
            return Ok(AutoresetStep {
                reward: 0.0,
                terminated: false,
                truncated: false,
                reset: true,
            });
        }
        let StepOutcome {
            reward,
            terminated,
            truncated,
            ..
        } = self.env.step(action)?;
        let ended = terminated || truncated;
        let reset = ended && self.mode == AutoresetMode::SameStep;
        if reset {
            self.env.observe(final_obs);
            self.env.reset(None, &Overrides::default())?;
        } else {
            self.ended = ended;
        }
        self.env.observe(obs);
        Ok(AutoresetStep {
            reward,
            terminated,
            truncated,
            reset,
        })
    }
}

/// A batch of environments of one task, each with its own random stream and autoreset.
#[derive(Clone, Debug)]
pub struct TaskBatch {
    envs: Vec<AutoReset>,
    final_observations: Vec<f64>,
    was_reset: Vec<bool>,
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
    /// `n ≥ 1` environments of `task` with next-step autoreset; environment i draws from
    /// stream `seed + i`.
    pub fn new(task: Arc<WallContactTask>, n: usize, seed: u64) -> Result<Self> {
        Self::with_mode(task, n, seed, AutoresetMode::NextStep)
    }

    /// `n ≥ 1` environments of `task` with autoreset `mode`; environment i draws from
    /// stream `seed + i`.
    pub fn with_mode(
        task: Arc<WallContactTask>,
        n: usize,
        seed: u64,
        mode: AutoresetMode,
    ) -> Result<Self> {
        if n == 0 {
            return Err(Error::input("num_envs", "must be at least 1"));
        }
        let envs = (0..n)
            .map(|i| {
                TaskEnv::new(task.clone(), seed.wrapping_add(i as u64))
                    .map(|e| AutoReset::new(e, mode))
            })
            .collect::<Result<Vec<_>>>()?;
        let no = task.observation_dim();
        Ok(Self {
            envs,
            final_observations: vec![0.0; n * no],
            was_reset: vec![false; n],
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
    pub fn envs(&self) -> impl ExactSizeIterator<Item = &TaskEnv> {
        self.envs.iter().map(AutoReset::env)
    }

    /// Environment `i`.
    pub fn env(&self, i: usize) -> Option<&TaskEnv> {
        self.envs.get(i).map(AutoReset::env)
    }

    /// The autoreset mode.
    pub fn mode(&self) -> AutoresetMode {
        self.envs[0].mode()
    }

    /// Resets every environment (with `seed`, environment i restarts stream `seed + i`) and
    /// writes the observations.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        overrides: &Overrides,
        observations: &mut [f64],
    ) -> Result<()> {
        self.reset_masked(None, seed, overrides, observations)
    }

    /// Resets the environments whose `mask` entry is true (all without a mask), writing
    /// their observations; with `seed`, environment i restarts stream `seed + i`. The other
    /// rows of `observations` are untouched.
    pub fn reset_masked(
        &mut self,
        mask: Option<&[bool]>,
        seed: Option<u64>,
        overrides: &Overrides,
        observations: &mut [f64],
    ) -> Result<()> {
        let n = self.envs.len();
        if let Some(m) = mask
            && m.len() != n
        {
            return Err(Error::input(
                "reset_mask",
                format!("needs {n} entries (got {})", m.len()),
            ));
        }
        let no = observations.len() / n;
        for (i, (env, obs)) in self
            .envs
            .iter_mut()
            .zip(observations.chunks_mut(no))
            .enumerate()
        {
            if mask.is_none_or(|m| m[i]) {
                env.reset(seed.map(|s| s.wrapping_add(i as u64)), overrides, obs)?;
            }
        }
        Ok(())
    }

    /// Steps every environment by its row of `actions` (`n × action_dim`), in parallel,
    /// writing into `out`; ended episodes restart by the batch's [`AutoresetMode`].
    pub fn step(&mut self, actions: &[f64], out: BatchOutput) -> Result<()> {
        let n = self.envs.len();
        let na = actions.len() / n;
        let no = out.observations.len() / n;
        let dim = self.envs[0].env().task().action_dim();
        for a in actions.chunks(na) {
            check_action(a, dim)?;
        }
        self.envs
            .par_iter_mut()
            .zip(actions.par_chunks(na))
            .zip(out.observations.par_chunks_mut(no))
            .zip(self.final_observations.par_chunks_mut(no))
            .zip(out.rewards.par_iter_mut())
            .zip(out.terminated.par_iter_mut())
            .zip(out.truncated.par_iter_mut())
            .zip(self.was_reset.par_iter_mut())
            .with_min_len(8)
            .try_for_each(|(((((((env, a), obs), fo), r), term), trunc), rs)| {
                let s = env.step(a, obs, fo)?;
                (*r, *term, *trunc, *rs) = (s.reward, s.terminated, s.truncated, s.reset);
                Ok(())
            })
    }

    /// Which environments were reset by the last step (in next-step mode instead of
    /// stepping; in same-step mode after their episode ended).
    pub fn was_reset(&self) -> &[bool] {
        &self.was_reset
    }

    /// Same-step mode: the final observations of the episodes that ended at the last step
    /// (the rows where [`TaskBatch::was_reset`] is true; other rows are stale),
    /// `n × observation_dim`.
    pub fn final_observations(&self) -> &[f64] {
        &self.final_observations
    }
}
