//! Reading and writing the learned controllers' models.
//!
//! Two formats are read, told apart by their first bytes:
//! * a **stable-baselines3 SAC zip** (`PK…`, the reference's `data/models/sac_model.zip`): its
//!   `policy.pth` is a PyTorch checkpoint, read by the `pytorch-reader` crate; the actor is
//!   `actor.latent_pi.0` (n_in→H), `actor.latent_pi.2` (H→H), `actor.mu` and `actor.log_std`
//!   (H→1);
//! * a **pendulum policy checkpoint** (`.safetensors`, written by [`save_checkpoint`] and by
//!   `pendulum train`): tensors `actor.l1.{weight,bias}`, `actor.l2.{weight,bias}`,
//!   `actor.mu.{weight,bias}` and, for SAC, `actor.log_std.{weight,bias}` (float32, PyTorch's
//!   `[out, in]` layout), with metadata `format = pendulum-policy`, `version = 1`,
//!   `algorithm = sac|ddpg`, `state_representation = 2|3` and free-form provenance.

use super::mlp::{Layers, Mlp};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// The value of the `format` metadata key of our checkpoints.
pub const CHECKPOINT_FORMAT: &str = "pendulum-policy";

/// Why a model could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// The file is unreadable or of an unknown format.
    #[error("{path}: {msg}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        msg: String,
    },
    /// A tensor is missing or of the wrong shape or type.
    #[error("{path}: tensor '{tensor}': {msg}")]
    Tensor {
        /// The file.
        path: String,
        /// The tensor.
        tensor: String,
        /// What is wrong.
        msg: String,
    },
}

/// The learning algorithm a model belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Soft actor-critic (a Gaussian policy: μ and log σ heads, tanh-squashed).
    Sac,
    /// Deep deterministic policy gradient (μ head, tanh).
    Ddpg,
}

impl Algorithm {
    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sac => "sac",
            Self::Ddpg => "ddpg",
        }
    }
}

/// A model read from a file.
#[derive(Debug, Clone)]
pub struct LoadedPolicy {
    /// The actor.
    pub mlp: Mlp,
    /// Its algorithm.
    pub algorithm: Algorithm,
    /// The state representation it was trained on, if the file says (our checkpoints do).
    pub state_representation: Option<u8>,
    /// The file's metadata (our checkpoints; empty for an SB3 zip).
    pub metadata: HashMap<String, String>,
}

/// Read a model (an SB3 SAC zip or our checkpoint); a bundled preset's model is compiled in.
pub fn load(path: &Path) -> Result<LoadedPolicy, PolicyError> {
    let p = path.display().to_string();
    let bytes = match crate::bundle::read_bytes(path) {
        Some(b) => b.to_vec(),
        None => std::fs::read(path).map_err(|e| PolicyError::File { path: p.clone(), msg: e.to_string() })?,
    };
    if bytes.starts_with(b"PK") { load_sb3_zip(&p, bytes) } else { load_checkpoint(&p, &bytes) }
}

fn load_sb3_zip(p: &str, bytes: Vec<u8>) -> Result<LoadedPolicy, PolicyError> {
    let file_err = |msg: String| PolicyError::File { path: p.to_string(), msg };
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| file_err(format!("not a stable-baselines3 zip: {e}")))?;
    let mut pth = Vec::new();
    zip.by_name("policy.pth")
        .map_err(|e| file_err(format!("no policy.pth in the zip ({e}); is it a stable-baselines3 model?")))?
        .read_to_end(&mut pth)
        .map_err(|e| file_err(e.to_string()))?;
    // pytorch-reader reads a checkpoint's tensors from a file: a private temporary copy
    // (created exclusively with a random name, mode 0600; removed when dropped)
    let mut tmp = tempfile::Builder::new()
        .prefix("pendulum-policy-")
        .suffix(".pth")
        .tempfile()
        .map_err(|e| file_err(format!("temporary copy: {e}")))?;
    std::io::Write::write_all(&mut tmp, &pth).map_err(|e| file_err(format!("temporary copy: {e}")))?;
    let reader = pytorch_reader::PytorchReader::new(tmp.path());
    drop(tmp);
    let reader = reader.map_err(|e| file_err(format!("policy.pth: {e}")))?;
    let tensor = |name: &str| -> Result<(Vec<usize>, Vec<f32>), PolicyError> {
        let terr = |msg: String| PolicyError::Tensor { path: p.to_string(), tensor: name.to_string(), msg };
        let t = reader
            .get(name)
            .ok_or_else(|| terr("missing (a SAC actor has actor.latent_pi.0/2, actor.mu and actor.log_std)".into()))?;
        if t.dtype() != pytorch_reader::DType::F32 {
            return Err(terr(format!("dtype {:?} (accepted: F32)", t.dtype())));
        }
        let bytes = t.read().map_err(|e| terr(e.to_string()))?;
        Ok((t.shape().to_vec(), f32s(&bytes)))
    };
    let mlp = assemble(p, &tensor, ["actor.latent_pi.0", "actor.latent_pi.2", "actor.mu", "actor.log_std"], true)?;
    Ok(LoadedPolicy { mlp, algorithm: Algorithm::Sac, state_representation: None, metadata: HashMap::new() })
}

fn load_checkpoint(p: &str, bytes: &[u8]) -> Result<LoadedPolicy, PolicyError> {
    let file_err = |msg: String| PolicyError::File { path: p.to_string(), msg };
    let (_, meta) = safetensors::SafeTensors::read_metadata(bytes).map_err(|e| {
        file_err(format!("neither a stable-baselines3 zip nor a pendulum policy checkpoint (.safetensors): {e}"))
    })?;
    let metadata = meta.metadata().clone().unwrap_or_default();
    let key = |k: &str| metadata.get(k).map(String::as_str);
    if key("format") != Some(CHECKPOINT_FORMAT) {
        return Err(file_err(format!(
            "a safetensors file without metadata format = \"{CHECKPOINT_FORMAT}\" (found {:?}); not a pendulum policy",
            key("format")
        )));
    }
    if key("version") != Some("1") {
        return Err(file_err(format!("checkpoint version {:?} (accepted: \"1\")", key("version"))));
    }
    let algorithm = match key("algorithm") {
        Some("sac") => Algorithm::Sac,
        Some("ddpg") => Algorithm::Ddpg,
        other => return Err(file_err(format!("metadata algorithm = {other:?} (accepted: \"sac\", \"ddpg\")"))),
    };
    let state_representation = match key("state_representation") {
        Some("2") => 2,
        Some("3") => 3,
        other => return Err(file_err(format!("metadata state_representation = {other:?} (accepted: \"2\", \"3\")"))),
    };
    let st = safetensors::SafeTensors::deserialize(bytes).map_err(|e| file_err(e.to_string()))?;
    let tensor = |name: &str| -> Result<(Vec<usize>, Vec<f32>), PolicyError> {
        let terr = |msg: String| PolicyError::Tensor { path: p.to_string(), tensor: name.to_string(), msg };
        let t = st.tensor(name).map_err(|_| terr("missing".into()))?;
        if t.dtype() != safetensors::Dtype::F32 {
            return Err(terr(format!("dtype {:?} (accepted: F32)", t.dtype())));
        }
        Ok((t.shape().to_vec(), f32s(t.data())))
    };
    let sac = algorithm == Algorithm::Sac;
    let mlp = assemble(p, &tensor, ["actor.l1", "actor.l2", "actor.mu", "actor.log_std"], sac)?;
    if mlp.n_in() != usize::from(state_representation) {
        return Err(PolicyError::Tensor {
            path: p.to_string(),
            tensor: "actor.l1.weight".into(),
            msg: format!("{} inputs, but the metadata says state_representation = {state_representation}", mlp.n_in()),
        });
    }
    Ok(LoadedPolicy { mlp, algorithm, state_representation: Some(state_representation), metadata })
}

type TensorFn<'a> = dyn Fn(&str) -> Result<(Vec<usize>, Vec<f32>), PolicyError> + 'a;

/// Read the four layers named `names` (prefixes of `.weight`/`.bias`) and check their shapes.
fn assemble(p: &str, tensor: &TensorFn<'_>, names: [&str; 4], with_log_std: bool) -> Result<Mlp, PolicyError> {
    let [l1, l2, mu, ls] = names;
    let shape_err = |name: String, got: &[usize], want: String| PolicyError::Tensor {
        path: p.to_string(),
        tensor: name,
        msg: format!("shape {got:?} (accepted: {want})"),
    };
    let (s, w1) = tensor(&format!("{l1}.weight"))?;
    let &[hidden, n_in] = s.as_slice() else {
        return Err(shape_err(format!("{l1}.weight"), &s, "[H, 2] or [H, 3]".into()));
    };
    if !(2..=3).contains(&n_in) || hidden == 0 || hidden > super::mlp::MAX_HIDDEN {
        return Err(shape_err(format!("{l1}.weight"), &s, format!("[H ≤ {}, 2 or 3]", super::mlp::MAX_HIDDEN)));
    }
    let get = |name: String, want: &[usize]| -> Result<Vec<f32>, PolicyError> {
        let (s, v) = tensor(&name)?;
        if s != want {
            return Err(shape_err(name, &s, format!("{want:?}")));
        }
        Ok(v)
    };
    let log_std = if with_log_std {
        Some((get(format!("{ls}.weight"), &[1, hidden])?, get(format!("{ls}.bias"), &[1])?[0]))
    } else {
        None
    };
    let layers = Layers {
        n_in,
        hidden,
        w1,
        b1: get(format!("{l1}.bias"), &[hidden])?,
        w2: get(format!("{l2}.weight"), &[hidden, hidden])?,
        b2: get(format!("{l2}.bias"), &[hidden])?,
        w_mu: get(format!("{mu}.weight"), &[1, hidden])?,
        b_mu: get(format!("{mu}.bias"), &[1])?[0],
        log_std,
    };
    Mlp::new(layers).map_err(|e| PolicyError::File { path: p.to_string(), msg: e.to_string() })
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

/// Write `mlp` as our checkpoint; `provenance` is stored as extra metadata (e.g. the command).
pub fn save_checkpoint(
    path: &Path,
    mlp: &Mlp,
    algorithm: Algorithm,
    provenance: &[(&str, String)],
) -> Result<(), PolicyError> {
    let p = path.display().to_string();
    let file_err = |msg: String| PolicyError::File { path: p.clone(), msg };
    if (algorithm == Algorithm::Sac) != mlp.has_log_std() {
        return Err(file_err(format!(
            "a {} checkpoint {} a log-std head",
            algorithm.as_str(),
            if mlp.has_log_std() { "cannot have" } else { "needs" }
        )));
    }
    let l = mlp.layers();
    let h = l.hidden;
    let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let mut data: Vec<(String, Vec<usize>, Vec<u8>)> = vec![
        ("actor.l1.weight".into(), vec![h, l.n_in], bytes(&l.w1)),
        ("actor.l1.bias".into(), vec![h], bytes(&l.b1)),
        ("actor.l2.weight".into(), vec![h, h], bytes(&l.w2)),
        ("actor.l2.bias".into(), vec![h], bytes(&l.b2)),
        ("actor.mu.weight".into(), vec![1, h], bytes(&l.w_mu)),
        ("actor.mu.bias".into(), vec![1], bytes(&[l.b_mu])),
    ];
    if let Some((w, b)) = &l.log_std {
        data.push(("actor.log_std.weight".into(), vec![1, h], bytes(w)));
        data.push(("actor.log_std.bias".into(), vec![1], bytes(&[*b])));
    }
    let views = data
        .iter()
        .map(|(n, s, d)| {
            safetensors::tensor::TensorView::new(safetensors::Dtype::F32, s.clone(), d).map(|v| (n.clone(), v))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| file_err(e.to_string()))?;
    let mut meta: HashMap<String, String> = provenance.iter().map(|(k, v)| ((*k).to_string(), v.clone())).collect();
    meta.insert("format".into(), CHECKPOINT_FORMAT.into());
    meta.insert("version".into(), "1".into());
    meta.insert("algorithm".into(), algorithm.as_str().into());
    meta.insert("state_representation".into(), l.n_in.to_string());
    let out = safetensors::serialize(views, Some(meta)).map_err(|e| file_err(e.to_string()))?;
    std::fs::write(path, out).map_err(|e| file_err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mlp(n_in: usize, hidden: usize, log_std: bool) -> Mlp {
        let v = |k: usize, s: f32| (0..k).map(|i| ((i as f32) * 0.37 + s).sin() * 0.3).collect::<Vec<f32>>();
        Mlp::new(Layers {
            n_in,
            hidden,
            w1: v(hidden * n_in, 0.1),
            b1: v(hidden, 0.2),
            w2: v(hidden * hidden, 0.3),
            b2: v(hidden, 0.4),
            w_mu: v(hidden, 0.5),
            b_mu: 0.05,
            log_std: log_std.then(|| (v(hidden, 0.6), -1.0)),
        })
        .expect("valid")
    }

    #[test]
    fn a_checkpoint_round_trips_bit_exactly_with_its_metadata() {
        let dir = tempfile::tempdir().expect("tempdir");
        for (alg, n_in, ls) in [(Algorithm::Sac, 2, true), (Algorithm::Ddpg, 3, false)] {
            let path = dir.path().join(format!("{}.safetensors", alg.as_str()));
            let m = mlp(n_in, 24, ls);
            save_checkpoint(&path, &m, alg, &[("command", "pendulum train".into())]).expect("saved");
            let back = load(&path).expect("loaded");
            assert_eq!(back.mlp, m);
            assert_eq!(back.algorithm, alg);
            assert_eq!(back.state_representation, Some(n_in as u8));
            assert_eq!(back.metadata.get("command").map(String::as_str), Some("pendulum train"));
        }
    }

    #[test]
    fn wrong_files_are_refused_naming_what_is_wrong() {
        let dir = tempfile::tempdir().expect("tempdir");
        let junk = dir.path().join("junk.bin");
        std::fs::write(&junk, b"hello, this is not a model").expect("write");
        let e = load(&junk).unwrap_err().to_string();
        assert!(e.contains("neither a stable-baselines3 zip nor a pendulum policy checkpoint"), "{e}");
        let e = load(&dir.path().join("absent.safetensors")).unwrap_err().to_string();
        assert!(e.contains("absent.safetensors"), "{e}");
        // a DDPG model cannot carry a log-std head
        let e = save_checkpoint(&dir.path().join("x"), &mlp(2, 4, true), Algorithm::Ddpg, &[]).unwrap_err();
        assert!(e.to_string().contains("cannot have a log-std head"), "{e}");
        // a foreign safetensors file (no format metadata)
        let d = vec![0u8; 4];
        let v = safetensors::tensor::TensorView::new(safetensors::Dtype::F32, vec![1], &d).expect("view");
        let bytes = safetensors::serialize([("x", v)], None).expect("ser");
        let foreign = dir.path().join("foreign.safetensors");
        std::fs::write(&foreign, bytes).expect("write");
        let e = load(&foreign).unwrap_err().to_string();
        assert!(e.contains("without metadata format = \"pendulum-policy\""), "{e}");
    }
}
