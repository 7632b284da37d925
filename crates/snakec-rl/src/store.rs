//! Checkpoints and saved policies as safetensors: named f64 tensors and a header of
//! strings (counters, settings, the generator's state as JSON). One format serves
//! both, and NumPy (`safetensors.numpy.load_file`) and PyTorch read it as it is.

use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;
use std::collections::{BTreeMap, HashMap};

/// Tensors and header strings, by name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Store {
    pub tensors: BTreeMap<String, (Vec<usize>, Vec<f64>)>,
    pub meta: BTreeMap<String, String>,
}

/// What can be written into a [`Store`] under a name prefix and read back exactly.
pub trait Persist {
    fn save(&self, name: &str, s: &mut Store);
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String>;
}

impl Store {
    pub fn put(&mut self, name: &str, shape: Vec<usize>, data: &[f64]) {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len());
        self.tensors.insert(name.to_string(), (shape, data.to_vec()));
    }

    pub fn put_vec(&mut self, name: &str, data: &[f64]) {
        self.put(name, vec![data.len()], data);
    }

    pub fn tensor(&self, name: &str) -> Result<&[f64], String> {
        self.tensors.get(name).map(|(_, d)| d.as_slice()).ok_or_else(|| format!("the file has no tensor `{name}`"))
    }

    /// Copies tensor `name` into `out`, which must have its length.
    pub fn read_into(&self, name: &str, out: &mut Vec<f64>, len: usize) -> Result<(), String> {
        let d = self.tensor(name)?;
        if d.len() != len {
            return Err(format!("tensor `{name}` has {} values where {len} were expected", d.len()));
        }
        out.clear();
        out.extend_from_slice(d);
        Ok(())
    }

    pub fn set(&mut self, key: &str, value: impl ToString) {
        self.meta.insert(key.to_string(), value.to_string());
    }

    pub fn get(&self, key: &str) -> Result<&str, String> {
        self.meta.get(key).map(String::as_str).ok_or_else(|| format!("the file's header has no `{key}`"))
    }

    pub fn parse<T: std::str::FromStr>(&self, key: &str) -> Result<T, String> {
        let v = self.get(key)?;
        v.parse().map_err(|_| format!("the header's `{key}` = `{v}` is not what was expected"))
    }

    pub fn set_json<T: serde::Serialize>(&mut self, key: &str, value: &T) {
        self.set(key, serde_json::to_string(value).expect("plain data serialises"));
    }

    pub fn get_json<T: serde::de::DeserializeOwned>(&self, key: &str) -> Result<T, String> {
        serde_json::from_str(self.get(key)?).map_err(|e| format!("the header's `{key}`: {e}"))
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let bytes: Vec<(&String, Vec<u8>)> =
            self.tensors.iter().map(|(k, (_, d))| (k, d.iter().flat_map(|v| v.to_le_bytes()).collect())).collect();
        let views: Vec<(&String, TensorView)> = bytes
            .iter()
            .zip(self.tensors.values())
            .map(|((k, b), (shape, _))| (*k, TensorView::new(Dtype::F64, shape.clone(), b).expect("sizes agree")))
            .collect();
        let meta: HashMap<String, String> = self.meta.clone().into_iter().collect();
        let mut out = safetensors::serialize(views, Some(meta)).expect("a store serialises");
        sort_header(&mut out);
        out
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Store, String> {
        let st = SafeTensors::deserialize(bytes).map_err(|e| format!("not a safetensors file: {e}"))?;
        let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| format!("not a safetensors file: {e}"))?;
        let mut s = Store::default();
        if let Some(m) = header.metadata() {
            s.meta = m.clone().into_iter().collect();
        }
        for (name, view) in st.tensors() {
            if view.dtype() != Dtype::F64 {
                return Err(format!("tensor `{name}` is {:?}, not F64", view.dtype()));
            }
            let data =
                view.data().chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
            s.tensors.insert(name, (view.shape().to_vec(), data));
        }
        Ok(s)
    }
}

/// safetensors writes its header's map in hash order, so two writes of one store could
/// differ. The header is rewritten with sorted keys: the same tokens, so the same
/// length, and the data offsets (relative to the header's end) stay valid.
fn sort_header(bytes: &mut [u8]) {
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
    let header = &bytes[8..8 + n];
    let value: serde_json::Value = serde_json::from_slice(header).expect("safetensors wrote JSON");
    let sorted = serde_json::to_string(&value).expect("JSON serialises");
    assert!(sorted.len() <= n, "a sorted header is no longer than the original");
    let mut padded = sorted.into_bytes();
    padded.resize(n, b' ');
    bytes[8..8 + n].copy_from_slice(&padded);
}

impl Persist for crate::nn::Mlp {
    fn save(&self, name: &str, s: &mut Store) {
        s.put_vec(name, &self.params);
        s.set_json(&format!("{name}.sizes"), &self.sizes);
        s.set_json(&format!("{name}.activations"), &(self.hidden, self.output));
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        let sizes: Vec<usize> = s.get_json(&format!("{name}.sizes"))?;
        if sizes != self.sizes {
            return Err(format!("network `{name}` has layers {sizes:?}, and this run's has {:?}", self.sizes));
        }
        let n = self.params.len();
        s.read_into(name, &mut self.params, n)
    }
}

impl Persist for crate::nn::Adam {
    fn save(&self, name: &str, s: &mut Store) {
        s.put_vec(&format!("{name}.m"), &self.m);
        s.put_vec(&format!("{name}.v"), &self.v);
        s.set(&format!("{name}.t"), self.t);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        let n = self.m.len();
        s.read_into(&format!("{name}.m"), &mut self.m, n)?;
        s.read_into(&format!("{name}.v"), &mut self.v, n)?;
        self.t = s.parse(&format!("{name}.t"))?;
        Ok(())
    }
}

impl Persist for crate::replay::Replay {
    fn save(&self, name: &str, s: &mut Store) {
        s.put(&format!("{name}.obs"), vec![self.len, self.obs_dim], &self.obs);
        s.put(&format!("{name}.action"), vec![self.len, self.act_dim], &self.action);
        s.put_vec(&format!("{name}.reward"), &self.reward);
        s.put(&format!("{name}.next"), vec![self.len, self.obs_dim], &self.next);
        s.put_vec(&format!("{name}.terminal"), &self.terminal);
        s.set(&format!("{name}.head"), self.head);
        s.set(&format!("{name}.len"), self.len);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        let len: usize = s.parse(&format!("{name}.len"))?;
        if len > self.capacity {
            return Err(format!(
                "replay `{name}` holds {len} transitions, more than this run's capacity {}",
                self.capacity
            ));
        }
        s.read_into(&format!("{name}.obs"), &mut self.obs, len * self.obs_dim)?;
        s.read_into(&format!("{name}.action"), &mut self.action, len * self.act_dim)?;
        s.read_into(&format!("{name}.reward"), &mut self.reward, len)?;
        s.read_into(&format!("{name}.next"), &mut self.next, len * self.obs_dim)?;
        s.read_into(&format!("{name}.terminal"), &mut self.terminal, len)?;
        self.head = s.parse(&format!("{name}.head"))?;
        self.len = len;
        Ok(())
    }
}

impl Persist for rand::rngs::Xoshiro256PlusPlus {
    fn save(&self, name: &str, s: &mut Store) {
        s.set_json(name, self);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        *self = s.get_json(name)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_store_round_trips_exactly() {
        let mut s = Store::default();
        s.put("w", vec![2, 2], &[1.0, -0.0, f64::MIN_POSITIVE, 1.0 / 3.0]);
        s.set("epoch", 17);
        let back = Store::from_bytes(&s.to_bytes()).unwrap();
        assert_eq!(back, s);
        let w = back.tensor("w").unwrap();
        assert_eq!(w[1].to_bits(), (-0.0f64).to_bits(), "bits, not just values");
    }

    #[test]
    fn the_same_store_writes_the_same_bytes() {
        // Each write hashes the header's keys afresh; the sorted header hides that.
        let mut s = Store::default();
        for k in 0..20 {
            s.set(&format!("key{k}"), k);
        }
        s.put_vec("t", &[1.0]);
        let first = s.to_bytes();
        assert!((0..8).all(|_| s.to_bytes() == first));
        assert_eq!(Store::from_bytes(&first).unwrap(), s);
    }

    #[test]
    fn garbage_is_an_error() {
        assert!(Store::from_bytes(b"not a file").is_err());
    }
}
