"""The suite types of ``sct_sdk.suites`` that ``sct_suites`` re-exports."""

from sct_sdk.suites import PAPER_BUCKETS, Bucket, CertifiedTask, Suite, SuiteTask, TaskFamily, bucket_of

__all__ = ["PAPER_BUCKETS", "Bucket", "CertifiedTask", "Suite", "SuiteTask", "TaskFamily", "bucket_of"]
