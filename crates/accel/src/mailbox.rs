//! Mailboxing (Amanatides and Woo 1987): a triangle stored in several cells of a space
//! partition is tested once per query. Each thread keeps one stamp per triangle; a query
//! takes a fresh stamp, and a triangle whose slot already holds it was seen.

use std::cell::RefCell;

thread_local! {
    static STAMPS: RefCell<(Vec<u32>, u32)> = const { RefCell::new((Vec::new(), 0)) };
}

/// The seen-set of one query.
pub(crate) struct Mailbox<'a> {
    stamps: &'a mut [u32],
    stamp: u32,
}

impl Mailbox<'_> {
    /// Whether `id` is seen for the first time in this query (and marks it seen).
    #[inline(always)]
    pub(crate) fn first_visit(&mut self, id: u32) -> bool {
        match self.stamps.get_mut(id as usize) {
            Some(s) if *s == self.stamp => false,
            Some(s) => {
                *s = self.stamp;
                true
            }
            None => true,
        }
    }
}

/// Runs `f` with a mailbox over triangle ids `0..n`, empty at the start.
pub(crate) fn with_mailbox<R>(n: usize, f: impl FnOnce(&mut Mailbox<'_>) -> R) -> R {
    STAMPS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut slot) => {
            let (stamps, counter) = &mut *slot;
            if stamps.len() < n {
                stamps.resize(n, 0);
            }
            *counter = counter.wrapping_add(1);
            if *counter == 0 {
                // Once every 2³² queries the old stamps could collide: start over.
                stamps.fill(0);
                *counter = 1;
            }
            let stamp = *counter;
            f(&mut Mailbox {
                stamps: &mut stamps[..n],
                stamp,
            })
        }
        // A query run from inside another one's callback gets its own.
        Err(_) => f(&mut Mailbox {
            stamps: &mut vec![0; n],
            stamp: 1,
        }),
    })
}
