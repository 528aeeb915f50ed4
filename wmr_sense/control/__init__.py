"""Reference trajectories and the book's controllers."""
