# eigentrackd, the on-device program: issue 5. Nothing is built here yet.
