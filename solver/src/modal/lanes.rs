//! The lanes' work queues, with work stealing between the two lanes that face each other.
//!
//! The spectrum is cut into lanes of about equal mode counts, but not of equal work: on the
//! default model the lane of the dense low spectrum (clusters of rail modes, more restarts and
//! splits) ran 126 s while the other finished at 90 s. Each lane therefore keeps its slices in
//! a queue that the neighbouring lane may take from once its own queue is empty:
//!
//! - a lane running upwards pops the front of its queue, one running downwards the back;
//! - a thief takes from the other end, the slice next to its own last one, so that it keeps
//!   deflating its previous slice's modes; only lanes facing each other (the last lane runs
//!   down, its neighbour up) steal, because two lanes running the same way would compete for
//!   the same end;
//! - a lane may keep converged modes beyond its slice (a head start on its next slice) only up
//!   to the far end of its queue's next slice, which is then reserved: it stays with its owner,
//!   as do the halves of a slice that did not converge and was split (its owner has modes in
//!   them). A thief takes only unreserved slices, and a stolen slice keeps no modes beyond
//!   itself. Every mode is therefore found by exactly one lane, which the final count against
//!   the Sturm count checks.

use super::plan::Slice;
use std::collections::VecDeque;
use std::sync::Mutex;

/// Order in which a lane solves its slices.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(super) enum Direction {
    Up,
    Down,
}

/// The direction of lane `index` of `count`: the last lane (if there are several) runs down, so
/// that both ends of the spectrum start a lane.
pub(super) fn direction(index: usize, count: usize) -> Direction {
    if index > 0 && index + 1 == count {
        Direction::Down
    } else {
        Direction::Up
    }
}

/// A slice handed to a lane, with the range (rad²/s²) in which it may accept converged modes:
/// the slice itself, extended on the side of the lane's next slice up to that slice's far end.
#[derive(Clone, Copy)]
pub(super) struct Assignment {
    pub(super) slice: Slice,
    pub(super) accept: (f64, f64),
    /// Taken from the neighbouring lane's queue.
    pub(super) stolen: bool,
}

/// A lane's slices, each marked when only its owner may solve it.
type Queue = VecDeque<(Slice, bool)>;

/// The queues of all lanes; `None` until a lane has planned its slices.
pub(super) struct LaneQueues {
    queues: Vec<Mutex<Option<Queue>>>,
}

impl LaneQueues {
    pub(super) fn new(count: usize) -> Self {
        Self {
            queues: (0..count).map(|_| Mutex::new(None)).collect(),
        }
    }

    /// Makes lane `index`'s slices (ascending) available to it and to its neighbour.
    pub(super) fn publish(&self, index: usize, slices: VecDeque<Slice>) {
        *lock(&self.queues[index]) = Some(slices.into_iter().map(|s| (s, false)).collect());
    }

    /// Puts the halves of a split slice back at the end of lane `index`'s queue that it pops
    /// next (`lower` below `upper`), reserved for it.
    pub(super) fn push_split(&self, index: usize, lower: Slice, upper: Slice) {
        let mut guard = lock(&self.queues[index]);
        let q = guard.get_or_insert_with(VecDeque::new);
        match direction(index, self.queues.len()) {
            Direction::Up => {
                q.push_front((upper, true));
                q.push_front((lower, true));
            }
            Direction::Down => {
                q.push_back((lower, true));
                q.push_back((upper, true));
            }
        }
    }

    /// The next slice for lane `index`: its own, else one taken from the neighbour it faces.
    pub(super) fn next(&self, index: usize) -> Option<Assignment> {
        let count = self.queues.len();
        let dir = direction(index, count);
        {
            let mut guard = lock(&self.queues[index]);
            if let Some(q) = guard.as_mut() {
                let popped = match dir {
                    Direction::Up => q.pop_front(),
                    Direction::Down => q.pop_back(),
                };
                if let Some((slice, _)) = popped {
                    let next = match dir {
                        Direction::Up => q.front_mut(),
                        Direction::Down => q.back_mut(),
                    };
                    let accept = accept_range(&slice, next.as_ref().map(|n| &n.0), dir);
                    if let Some(n) = next {
                        n.1 |= accept != (slice.a, slice.b);
                    }
                    return Some(Assignment {
                        slice,
                        accept,
                        stolen: false,
                    });
                }
            }
        }
        let victim = match dir {
            Direction::Down => index.checked_sub(1)?,
            Direction::Up if index + 2 == count => index + 1,
            Direction::Up => return None,
        };
        if direction(victim, count) == dir {
            return None;
        }
        let mut guard = lock(&self.queues[victim]);
        let q = guard.as_mut()?;
        let candidate = match dir {
            Direction::Up => q.front(),
            Direction::Down => q.back(),
        };
        if candidate.is_none_or(|&(_, reserved)| reserved) {
            return None;
        }
        let (slice, _) = match dir {
            Direction::Up => q.pop_front(),
            Direction::Down => q.pop_back(),
        }?;
        Some(Assignment {
            slice,
            accept: (slice.a, slice.b),
            stolen: true,
        })
    }
}

/// `slice` extended towards `next` (the lane's next slice, if any) up to its far end, when the
/// two are adjacent (they share the inertia count at the cut).
fn accept_range(slice: &Slice, next: Option<&Slice>, dir: Direction) -> (f64, f64) {
    match (dir, next) {
        (Direction::Up, Some(n)) if n.a == slice.b => (slice.a, n.b),
        (Direction::Down, Some(n)) if n.b == slice.a => (n.a, slice.b),
        _ => (slice.a, slice.b),
    }
}

/// A poisoned queue (a lane panicked) is still a valid queue: take it.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slices(edges: &[f64]) -> VecDeque<Slice> {
        edges
            .windows(2)
            .enumerate()
            .map(|(i, w)| Slice {
                a: w[0],
                na: i,
                b: w[1],
                nb: i + 1,
            })
            .collect()
    }

    #[test]
    fn lanes_take_their_own_slices_in_order_then_steal_from_the_far_end() {
        let lanes = LaneQueues::new(2);
        lanes.publish(0, slices(&[0.0, 1.0, 2.0, 3.0]));
        lanes.publish(1, slices(&[3.0, 4.0, 5.0]));
        let up = lanes.next(0).unwrap();
        assert_eq!((up.slice.a, up.accept, up.stolen), (0.0, (0.0, 2.0), false));
        let down = lanes.next(1).unwrap();
        assert_eq!((down.slice.a, down.accept, down.stolen), (4.0, (3.0, 5.0), false));
        let down = lanes.next(1).unwrap();
        assert_eq!((down.slice.a, down.accept), (3.0, (3.0, 4.0)));
        // Lane 1 is empty: it takes lane 0's top slice, next to its own last one, and keeps
        // nothing beyond it.
        let stolen = lanes.next(1).unwrap();
        assert_eq!(
            (stolen.slice.a, stolen.accept, stolen.stolen),
            (2.0, (2.0, 3.0), true)
        );
        // [1, 2) is reserved: lane 0 may have carried modes into it while solving [0, 1).
        assert!(lanes.next(1).is_none());
        let up = lanes.next(0).unwrap();
        assert_eq!((up.slice.a, up.accept), (1.0, (1.0, 2.0)));
        assert!(lanes.next(0).is_none() && lanes.next(1).is_none());
    }

    #[test]
    fn split_halves_go_back_to_the_end_the_lane_pops() {
        let lanes = LaneQueues::new(2);
        lanes.publish(0, slices(&[0.0, 2.0, 3.0]));
        lanes.publish(1, slices(&[3.0, 4.0]));
        let s = lanes.next(0).unwrap().slice;
        let (lo, hi) = super::super::plan::halves(&s, 1.0, 0);
        lanes.push_split(0, lo, hi);
        assert_eq!(lanes.next(0).unwrap().slice.b, 1.0);
        let d = lanes.next(1).unwrap().slice;
        let (lo, hi) = super::super::plan::halves(&d, 3.5, 0);
        lanes.push_split(1, lo, hi);
        assert_eq!(lanes.next(1).unwrap().slice.a, 3.5);
    }

    #[test]
    fn halves_of_a_split_slice_stay_with_their_owner() {
        // Lane 0 found some modes in [0, 2) before splitting it: neither half may be stolen,
        // whatever the length of the queue; [2, 3), never touched, may.
        let lanes = LaneQueues::new(2);
        lanes.publish(0, slices(&[0.0, 2.0, 3.0]));
        lanes.publish(1, VecDeque::new());
        let s = lanes.next(0).unwrap().slice;
        assert!(lanes.next(1).is_none(), "[2, 3) is lane 0's next slice, reserved");
        let (lo, hi) = super::super::plan::halves(&s, 1.0, 0);
        lanes.push_split(0, lo, hi);
        assert!(lanes.next(1).is_none());
        assert_eq!(lanes.next(0).unwrap().slice.a, 0.0);
        assert_eq!(lanes.next(0).unwrap().slice.a, 1.0);
        assert_eq!(lanes.next(0).unwrap().slice.a, 2.0);
        assert!(lanes.next(0).is_none() && lanes.next(1).is_none());
    }

    #[test]
    fn an_untouched_slice_beyond_the_next_may_be_stolen() {
        let lanes = LaneQueues::new(2);
        lanes.publish(0, slices(&[0.0, 1.0, 2.0, 3.0]));
        lanes.publish(1, VecDeque::new());
        lanes.next(0).unwrap();
        let stolen = lanes.next(1).unwrap();
        assert_eq!((stolen.slice.a, stolen.stolen), (2.0, true));
        assert!(lanes.next(1).is_none());
    }

    #[test]
    fn lanes_running_the_same_way_do_not_steal() {
        let lanes = LaneQueues::new(3);
        lanes.publish(0, VecDeque::new());
        lanes.publish(1, slices(&[1.0, 2.0, 3.0, 4.0]));
        lanes.publish(2, VecDeque::new());
        assert!(lanes.next(0).is_none());
        assert!(lanes.next(2).unwrap().stolen);
    }
}
