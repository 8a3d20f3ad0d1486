//! A state of the manipulation domain: where every object is, and where the human stands.

use super::{LocId, ObjId, PosId};

/// The location of every object and the human's position, packed in one boxed slice
/// (object locations in object order, then the position). Cheap to hash and compare.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct State(Box<[u16]>);

impl State {
    /// The state with object `o` at `locs[o]` and the human at `pos`.
    pub fn new(locs: &[LocId], pos: PosId) -> Self {
        let mut v = Vec::with_capacity(locs.len() + 1);
        v.extend_from_slice(locs);
        v.push(pos);
        State(v.into_boxed_slice())
    }

    /// Number of objects.
    pub fn num_objects(&self) -> usize {
        self.0.len() - 1
    }

    /// Where object `o` is.
    pub fn loc(&self, o: ObjId) -> LocId {
        self.0[o as usize]
    }

    /// Where every object is, in object order.
    pub fn locs(&self) -> &[LocId] {
        &self.0[..self.0.len() - 1]
    }

    /// Where the human stands.
    pub fn human(&self) -> PosId {
        self.0[self.0.len() - 1]
    }

    /// This state with object `o` moved to `l`.
    pub fn with_loc(&self, o: ObjId, l: LocId) -> Self {
        let mut v = self.0.clone();
        v[o as usize] = l;
        State(v)
    }

    /// This state with the human at `p`.
    pub fn with_human(&self, p: PosId) -> Self {
        let mut v = self.0.clone();
        let n = v.len();
        v[n - 1] = p;
        State(v)
    }

    /// The object in the gripper, if any.
    pub fn held(&self) -> Option<ObjId> {
        self.locs()
            .iter()
            .position(|&l| l == super::GRIPPER)
            .map(|o| o as ObjId)
    }
}
