//! Where output files go: a regular file replaced whole, a symbolic link followed (the link
//! stays), a fifo written through in place, a directory refused, nothing left behind.

mod common;

use std::os::unix::fs::FileTypeExt;

use common::{names, temp_dir};
use ergon_output::{output_target, write_file, OutputFile, OutputTarget};

#[test]
fn a_regular_file_is_replaced_whole_and_no_temporary_file_stays() {
    let dir = temp_dir("regular");
    let path = dir.join("out.txt");
    std::fs::write(&path, "old, longer than the new text").unwrap();
    write_file(&path, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(names(&dir), ["out.txt"]);
}

#[test]
fn an_output_dropped_before_commit_leaves_the_target_as_it_was() {
    let dir = temp_dir("dropped");
    let path = dir.join("out.txt");
    std::fs::write(&path, "old").unwrap();
    let mut out = OutputFile::create(&path).unwrap();
    out.write_bytes(b"half of it").unwrap();
    drop(out);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    assert_eq!(names(&dir), ["out.txt"]);
}

#[test]
fn a_symbolic_link_is_followed_and_stays_a_link() {
    let dir = temp_dir("symlink");
    std::os::unix::fs::symlink("sub/real.txt", dir.join("link.txt")).unwrap();
    std::fs::create_dir(dir.join("sub")).unwrap();
    let link = dir.join("link.txt");
    // A dangling link: the file it names is created.
    assert_eq!(
        output_target(&link).unwrap(),
        OutputTarget::Replace(dir.join("sub/real.txt"))
    );
    write_file(&link, b"through the link").unwrap();
    // Now that the file exists, the link leads to it, and it is replaced there.
    assert_eq!(
        output_target(&link).unwrap(),
        OutputTarget::Replace(std::fs::canonicalize(dir.join("sub/real.txt")).unwrap())
    );
    write_file(&link, b"again").unwrap();
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(
        std::fs::read_to_string(dir.join("sub/real.txt")).unwrap(),
        "again"
    );
    assert_eq!(names(&dir.join("sub")), ["real.txt"]);
}

#[test]
fn a_fifo_is_written_through_and_stays_a_fifo() {
    let dir = temp_dir("fifo");
    let fifo = dir.join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    assert_eq!(
        output_target(&fifo).unwrap(),
        OutputTarget::Through(fifo.clone())
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    write_file(&fifo, b"streamed").unwrap();
    assert_eq!(reader.join().unwrap(), "streamed");
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert_eq!(names(&dir), ["pipe"]);
}

#[test]
fn a_device_is_written_through_and_its_errors_are_reported() {
    assert_eq!(
        output_target(std::path::Path::new("/dev/full")).unwrap(),
        OutputTarget::Through("/dev/full".into())
    );
    let e = write_file(std::path::Path::new("/dev/full"), b"no room").unwrap_err();
    assert!(e.to_string().contains("/dev/full"), "{e}");
}

#[test]
fn a_directory_is_refused_and_links_that_loop_are_an_error() {
    let dir = temp_dir("dir");
    let e = write_file(&dir, b"x").unwrap_err();
    assert!(e.to_string().contains("is a directory"), "{e}");
    std::os::unix::fs::symlink("b", dir.join("a")).unwrap();
    std::os::unix::fs::symlink("a", dir.join("b")).unwrap();
    let e = write_file(&dir.join("a"), b"x").unwrap_err();
    assert!(
        e.to_string().to_lowercase().contains("too many levels"),
        "{e}"
    );
}
