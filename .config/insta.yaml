# Snapshot tests (insta) never write into the repository on their own: a
# mismatch fails the test and leaves no `.snap.new` file. To rewrite the
# snapshots, set SINEW_UPDATE_GOLDEN=1 for tools/test.sh or
# tools/update_golden.sh, which map it to INSTA_UPDATE=always (README,
# "Testing").
behavior:
  update: no
