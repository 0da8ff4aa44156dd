use super::*;

#[test]
fn the_layout_is_sixty_bytes_per_cell() {
    assert_eq!(MemoryLayout::BYTES_PER_CELL, 60);
    let l = MemoryLayout::for_grid(512, 512, 10, 1);
    assert_eq!(PoseRows::bytes_for(512), 96 * 512);
    assert_eq!(l.source_code_bytes, 512 * 512 / 4 + 512 * 512 / 8);
    // 15 sets of 4097 nodes and a clamp; the rate order of the 10 curves.
    let tables = 15 * (4097 * 4 + 8) + 10 * 4;
    assert_eq!(l.table_bytes, tables);
    assert_eq!(
        l.total_bytes(),
        60 * 512 * 512 + 512 * 512 / 4 + 512 * 512 / 8 + 20 * 512 + 96 * 512 + tables
    );
    // Within 64 B per cell on the benchmark's grid, with the worker too.
    assert!(l.total_bytes() <= 64 * 512 * 512);
    let two = MemoryLayout::for_grid(512, 512, 10, 2);
    assert_eq!(two.worker_bytes, RecordWorker::bytes_for(512));
    assert!(two.total_bytes() <= 64 * 512 * 512, "{}", two.total_bytes());
    assert!(l.check(64 * MIB).is_ok());
}

#[test]
fn a_small_budget_is_refused_naming_both_sizes() {
    let e = MemoryLayout::for_grid(512, 512, 10, 1).check(MIB).unwrap_err();
    assert_eq!(
        e,
        BudgetExceeded {
            needed: 16_132_316,
            limit: 1_048_576
        }
    );
    let text = e.to_string();
    assert!(text.contains("16132316 bytes (15.38 MiB)"), "{text}");
    assert!(text.contains("1048576 bytes (1.00 MiB)"), "{text}");
}
