"""Estimators: KF/EKF/UKF/PF, fusion, gating, trilateration, SLAM, consistency metrics."""
